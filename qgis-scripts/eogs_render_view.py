"""QGIS Processing script "Render training view": wraps `eogs render RUN_DIR --view NAME`.

Renders a view of a trained run (a training or test view of the scene, or the nadir camera)
with its appearance: shaded image, altitude, shadow factor, opacity, written as GeoTIFFs
(georeferenced in UTM for the nadir view) and loaded into the project; the nadir altitude gets
the DSM colour ramp over a hillshade.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from qgis.core import (  # noqa: E402
    QgsProcessingAlgorithm,
    QgsProcessingException,
    QgsProcessingOutputMultipleLayers,
    QgsProcessingParameterEnum,
    QgsProcessingParameterFile,
    QgsProcessingParameterFolderDestination,
    QgsProcessingParameterString,
)

import eogs_processing_common as common  # noqa: E402

PRODUCTS = ["image", "altitude", "shadow", "opacity"]


class EogsRenderView(QgsProcessingAlgorithm):
    RUN_DIR = "RUN_DIR"
    VIEW = "VIEW"
    PRODUCTS = "PRODUCTS"
    OUTPUT = "OUTPUT"

    def name(self):
        return "render_view"

    def displayName(self):
        return "Render training view"

    def group(self):
        return "eogs"

    def groupId(self):
        return "eogs"

    def shortHelpString(self):
        return ("Runs 'eogs render': renders a view of a run trained by 'eogs train' (a view "
                "name of the scene manifest, or 'nadir') with that view's appearance, as "
                "Float32 GeoTIFFs <view>_<product>.tif in the output folder. The eogs "
                "executable is the QGIS setting 'eogs/executable', else $EOGS_EXECUTABLE, else "
                "eogs on PATH.")

    def createInstance(self):
        return EogsRenderView()

    def initAlgorithm(self, config=None):
        self.addParameter(QgsProcessingParameterFile(
            self.RUN_DIR, "Run folder (written by eogs train)",
            behavior=QgsProcessingParameterFile.Folder))
        self.addParameter(QgsProcessingParameterString(
            self.VIEW, "View name (from the scene manifest) or 'nadir'", defaultValue="nadir"))
        self.addParameter(QgsProcessingParameterEnum(
            self.PRODUCTS, "Products", options=PRODUCTS, allowMultiple=True,
            defaultValue=list(range(len(PRODUCTS)))))
        self.addParameter(QgsProcessingParameterFolderDestination(
            self.OUTPUT, "Output folder"))
        self.addOutput(QgsProcessingOutputMultipleLayers("LAYERS", "Rendered products"))

    def processAlgorithm(self, parameters, context, feedback):
        run_dir = self.parameterAsFile(parameters, self.RUN_DIR, context)
        view = self.parameterAsString(parameters, self.VIEW, context).strip()
        if not view:
            raise QgsProcessingException("eogs render: the view name is empty; expected a view "
                                         "of the scene manifest or 'nadir'")
        products = [PRODUCTS[i] for i in
                    self.parameterAsEnums(parameters, self.PRODUCTS, context)] or PRODUCTS
        folder = self.parameterAsString(parameters, self.OUTPUT, context)
        os.makedirs(folder, exist_ok=True)
        prefix = os.path.join(folder, view)
        common.run_eogs(["render", run_dir, "--view", view, "-o", prefix, "--what",
                         ",".join(products), "--of", "GTiff", "--overwrite", "--progress"],
                        feedback)
        layers = []
        for product in products:
            path = "{}_{}.tif".format(prefix, product)
            if not os.path.isfile(path):
                raise QgsProcessingException("eogs render wrote no " + path)
            styles = ["dsm_colour", "dsm_hillshade"] if product == "altitude" and \
                view == "nadir" else []
            if styles:
                common.load_styled_raster(path, "{} {}".format(view, product), styles, context)
            else:
                common.load_raster(path, "{} {}".format(view, product), context)
            layers.append(path)
        return {self.OUTPUT: folder, "LAYERS": layers}
