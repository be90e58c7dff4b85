"""QGIS Processing script "Evaluate DSM against LiDAR": wraps `eogs eval PRED TRUTH`.

Scores a DSM against a truth DSM with the DFC2019/EOGS protocol (shared grid, water classes and
keep mask on the truth, NCC registration, MAE/RMSE/NMAD/completeness), writes the JSON report,
the signed error map and optionally the registered DSM, and loads the rasters with the eogs
styles (error map: diverging ramp; registered DSM: colour ramp over a hillshade).
"""

import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from qgis.core import (  # noqa: E402
    QgsProcessingAlgorithm,
    QgsProcessingException,
    QgsProcessingOutputNumber,
    QgsProcessingOutputString,
    QgsProcessingParameterBoolean,
    QgsProcessingParameterCrs,
    QgsProcessingParameterEnum,
    QgsProcessingParameterFile,
    QgsProcessingParameterFileDestination,
    QgsProcessingParameterNumber,
    QgsProcessingParameterRasterDestination,
    QgsProcessingParameterRasterLayer,
    QgsProcessingParameterString,
)

import eogs_processing_common as common  # noqa: E402

RESAMPLINGS = ["bilinear", "near", "cubic", "average"]


class EogsEvaluateDsm(QgsProcessingAlgorithm):
    PRED = "PRED"
    TRUTH = "TRUTH"
    TRUTH_SRS = "TRUTH_SRS"
    TRUTH_GEOREF = "TRUTH_GEOREF"
    CLS = "CLS"
    WATER_CLASSES = "WATER_CLASSES"
    MASK = "MASK"
    NO_REGISTER = "NO_REGISTER"
    MAX_SHIFT = "MAX_SHIFT"
    RESAMPLING = "RESAMPLING"
    REPORT = "REPORT"
    ERROR_MAP = "ERROR_MAP"
    REGISTERED = "REGISTERED"

    def name(self):
        return "evaluate_dsm"

    def displayName(self):
        return "Evaluate DSM against LiDAR"

    def group(self):
        return "eogs"

    def groupId(self):
        return "eogs"

    def shortHelpString(self):
        return ("Runs 'eogs eval': scores the predicted DSM against a truth DSM (LiDAR) with the "
                "DFC2019/EOGS protocol: both on the truth grid, water classes and a keep mask "
                "removed, the best horizontal shift (NCC) and the mean vertical offset applied, "
                "then MAE, RMSE, NMAD and completeness. Writes the JSON report and the signed "
                "error map (registered prediction - truth, metres). The eogs executable is the "
                "QGIS setting 'eogs/executable', else $EOGS_EXECUTABLE, else eogs on PATH.")

    def createInstance(self):
        return EogsEvaluateDsm()

    def initAlgorithm(self, config=None):
        self.addParameter(QgsProcessingParameterRasterLayer(self.PRED, "Predicted DSM"))
        self.addParameter(QgsProcessingParameterRasterLayer(
            self.TRUTH, "Truth DSM (LiDAR, e.g. <aoi>_DSM.tif)"))
        self.addParameter(QgsProcessingParameterCrs(
            self.TRUTH_SRS, "CRS of the truth when the file has none (e.g. EPSG:32617)",
            optional=True))
        self.addParameter(QgsProcessingParameterFile(
            self.TRUTH_GEOREF, "DFC2019 georeference sidecar of the truth (<aoi>_DSM.txt; "
            "default: beside the truth)", optional=True, fileFilter="Text (*.txt)"))
        self.addParameter(QgsProcessingParameterRasterLayer(
            self.CLS, "Classification on the truth grid (<aoi>_CLS.tif)", optional=True))
        self.addParameter(QgsProcessingParameterString(
            self.WATER_CLASSES, "Classification codes excluded (comma separated)",
            defaultValue="9"))
        self.addParameter(QgsProcessingParameterRasterLayer(
            self.MASK, "Keep mask on the truth grid (0 = excluded)", optional=True))
        self.addParameter(QgsProcessingParameterBoolean(
            self.NO_REGISTER, "No registration (no shift, no vertical offset)",
            defaultValue=False))
        self.addParameter(QgsProcessingParameterNumber(
            self.MAX_SHIFT, "Largest shift searched, truth pixels (-1 = no bound)",
            type=QgsProcessingParameterNumber.Integer, defaultValue=-1, minValue=-1))
        self.addParameter(QgsProcessingParameterEnum(
            self.RESAMPLING, "Resampling onto the truth grid", options=RESAMPLINGS,
            defaultValue=0))
        self.addParameter(QgsProcessingParameterFileDestination(
            self.REPORT, "Evaluation report", fileFilter="JSON (*.json)"))
        self.addParameter(QgsProcessingParameterRasterDestination(
            self.ERROR_MAP, "Error map (prediction - truth, m)"))
        self.addParameter(QgsProcessingParameterRasterDestination(
            self.REGISTERED, "Registered DSM on the truth grid", optional=True,
            createByDefault=False))
        for key, label in (("MAE_M", "MAE (m)"), ("RMSE_M", "RMSE (m)"),
                           ("NMAD_M", "NMAD (m)"), ("COMPLETENESS", "Completeness (0..1)")):
            self.addOutput(QgsProcessingOutputNumber(key, label))
        self.addOutput(QgsProcessingOutputString("HEADLINE", "Score quoted (with/without mask)"))

    def processAlgorithm(self, parameters, context, feedback):
        def raster_source(key):
            layer = self.parameterAsRasterLayer(parameters, key, context)
            return layer.source() if layer is not None else ""

        report = self.parameterAsFileOutput(parameters, self.REPORT, context)
        error_map = self.parameterAsOutputLayer(parameters, self.ERROR_MAP, context)
        registered = self.parameterAsOutputLayer(parameters, self.REGISTERED, context)
        arguments = ["eval", raster_source(self.PRED), raster_source(self.TRUTH),
                     "-o", report, "--error-map", error_map, "--overwrite", "--progress"]
        if registered:
            arguments += ["--registered", registered]
        truth_crs = self.parameterAsCrs(parameters, self.TRUTH_SRS, context)
        if truth_crs.isValid():
            arguments += ["--truth-srs", truth_crs.authid() or truth_crs.toWkt()]
        georef = self.parameterAsFile(parameters, self.TRUTH_GEOREF, context)
        if georef:
            arguments += ["--truth-georef", georef]
        if raster_source(self.CLS):
            arguments += ["--cls", raster_source(self.CLS)]
        water = self.parameterAsString(parameters, self.WATER_CLASSES, context).strip()
        if water:
            arguments += ["--water-classes", water.replace(" ", "")]
        if raster_source(self.MASK):
            arguments += ["--mask", raster_source(self.MASK)]
        if self.parameterAsBoolean(parameters, self.NO_REGISTER, context):
            arguments.append("--no-register")
        arguments += ["--max-shift", str(self.parameterAsInt(parameters, self.MAX_SHIFT, context))]
        arguments += ["--resampling",
                      RESAMPLINGS[self.parameterAsEnum(parameters, self.RESAMPLING, context)]]

        common.run_eogs(arguments, feedback)

        with open(report, encoding="utf-8") as stream:
            document = json.load(stream)
        headline = document["scores"][document["headline"]]
        metrics = headline["metrics"]
        feedback.pushInfo("{}: MAE {:.3f} m, RMSE {:.3f} m, NMAD {:.3f} m, completeness "
                          "{:.4f}".format(document["headline"], metrics["mae_m"],
                                          metrics["rmse_m"], metrics["nmad_m"],
                                          headline["completeness"]))
        if not os.path.isfile(error_map):
            raise QgsProcessingException("eogs eval wrote no error map at " + error_map)
        common.load_styled_raster(error_map, "eogs error map", ["error_map_diverging"], context,
                                  self.ERROR_MAP, rescale=False)
        results = {self.REPORT: report, self.ERROR_MAP: error_map,
                   "MAE_M": metrics["mae_m"], "RMSE_M": metrics["rmse_m"],
                   "NMAD_M": metrics["nmad_m"], "COMPLETENESS": headline["completeness"],
                   "HEADLINE": document["headline"]}
        if registered:
            common.load_styled_raster(registered, "eogs registered DSM",
                                      ["dsm_colour", "dsm_hillshade"], context, self.REGISTERED)
            results[self.REGISTERED] = registered
        return results
