"""QGIS Processing script "Reconstruct DSM from satellite images": wraps `eogs run`.

`eogs run IMAGES... -o OUT/` runs the whole pipeline (prepare, train with the chosen preset,
DSM, mesh, orthophoto, and the evaluation when a truth DSM is given) and lists its products in
OUT/run_report.json ("products": [{"stage", "kind", "path" relative to OUT, "description"}],
schemas/run_report.schema.json); the rasters among them are
loaded with the eogs styles (DSM: colour ramp over a hillshade; error map: diverging ramp).
"""

import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from qgis.core import (  # noqa: E402
    QgsProcessing,
    QgsProcessingAlgorithm,
    QgsProcessingException,
    QgsProcessingOutputFile,
    QgsProcessingParameterEnum,
    QgsProcessingParameterFolderDestination,
    QgsProcessingParameterMultipleLayers,
    QgsProcessingParameterNumber,
    QgsProcessingParameterRasterLayer,
)

import eogs_processing_common as common  # noqa: E402

PRESETS = ["eogspp", "eogs"]
# Styles per product kind of the run report; other rasters load with QGIS's default style.
STYLES = {"dsm": ["dsm_colour", "dsm_hillshade"], "dsm_nadir": ["dsm_colour", "dsm_hillshade"],
          "error_map": ["error_map_diverging"]}
RASTER_SUFFIXES = (".tif", ".tiff", ".vrt")


class EogsReconstructDsm(QgsProcessingAlgorithm):
    IMAGES = "IMAGES"
    PRESET = "PRESET"
    TRUTH = "TRUTH"
    ITERATIONS = "ITERATIONS"
    OUTPUT = "OUTPUT"

    def name(self):
        return "reconstruct_dsm"

    def displayName(self):
        return "Reconstruct DSM from satellite images"

    def group(self):
        return "eogs"

    def groupId(self):
        return "eogs"

    def shortHelpString(self):
        return ("Runs 'eogs run': from multi-view satellite images with RPC cameras (NITF with "
                "RPC00B, GeoTIFF with RPC tags, or any GDAL raster with an RPB/_RPC.TXT) to a "
                "DSM GeoTIFF (UTM), a mesh, an orthophoto and, given a truth DSM, an accuracy "
                "report. Long: hours on a few CPU cores for a full scene; cancelling stops it, "
                "and running again into the same folder resumes. The eogs executable is the QGIS "
                "setting 'eogs/executable', else $EOGS_EXECUTABLE, else eogs on PATH.")

    def createInstance(self):
        return EogsReconstructDsm()

    def initAlgorithm(self, config=None):
        self.addParameter(QgsProcessingParameterMultipleLayers(
            self.IMAGES, "Satellite images (with RPC)", layerType=QgsProcessing.TypeRaster))
        self.addParameter(QgsProcessingParameterEnum(
            self.PRESET, "Method preset", options=PRESETS, defaultValue=0))
        self.addParameter(QgsProcessingParameterRasterLayer(
            self.TRUTH, "Truth DSM to evaluate against (optional)", optional=True))
        self.addParameter(QgsProcessingParameterNumber(
            self.ITERATIONS, "Training iterations (empty: the preset's)",
            type=QgsProcessingParameterNumber.Integer, minValue=1, optional=True))
        self.addParameter(QgsProcessingParameterFolderDestination(self.OUTPUT, "Output folder"))
        self.addOutput(QgsProcessingOutputFile("RUN_REPORT", "Run report (JSON)"))

    def processAlgorithm(self, parameters, context, feedback):
        images = [layer.source() for layer in
                  self.parameterAsLayerList(parameters, self.IMAGES, context)]
        if len(images) < 2:
            raise QgsProcessingException("eogs run: {} image(s) given; expected at least 2 views "
                                         "of the same area".format(len(images)))
        folder = self.parameterAsString(parameters, self.OUTPUT, context)
        arguments = ["run"] + images + [
            "-o", folder, "--preset",
            PRESETS[self.parameterAsEnum(parameters, self.PRESET, context)], "--progress"]
        truth = self.parameterAsRasterLayer(parameters, self.TRUTH, context)
        if truth is not None:
            arguments += ["--truth", truth.source()]
        if parameters.get(self.ITERATIONS) not in (None, ""):
            arguments += ["--iterations",
                          str(self.parameterAsInt(parameters, self.ITERATIONS, context))]
        common.run_eogs(arguments, feedback)

        report_path = os.path.join(folder, "run_report.json")
        if not os.path.isfile(report_path):
            raise QgsProcessingException("eogs run wrote no run report at " + report_path)
        with open(report_path, encoding="utf-8") as stream:
            products = json.load(stream).get("products", [])
        for product in products:
            kind, relative = product.get("kind", ""), product.get("path", "")
            path = os.path.join(folder, relative) if isinstance(relative, str) else ""
            if not path.lower().endswith(RASTER_SUFFIXES) or not os.path.isfile(path):
                continue
            name = "eogs " + kind.replace("_", " ")
            if kind in STYLES:
                common.load_styled_raster(path, name, STYLES[kind], context)
            else:
                common.load_raster(path, name, context)
        return {self.OUTPUT: folder, "RUN_REPORT": report_path}
