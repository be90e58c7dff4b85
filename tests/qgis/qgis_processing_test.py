#!/usr/bin/env python3
"""The eogs QGIS Processing scripts in real, headless QGIS (QT_QPA_PLATFORM=offscreen).

qgis_processing_test.py --eogs BINARY --source SOURCE_DIR --data DATA_DIR

Starts QgsApplication with a throw-away profile, initialises Processing, registers
qgis-scripts/ as a scripts folder (as a user would), then runs "Evaluate DSM against LiDAR"
through processing.run on the JAX_068 truth and the s2p peer DSM: checks the metrics, the
progress, the loaded layers (CRS, extent, styles), a failing input (the tool's ERROR line in
the QgsProcessingException), a missing input, a bad executable setting and cancelling; and
"Render training view" on a few-iteration run of a small synthetic scene.
Exit 0 = all passed, 77 = skipped (CTest SKIP_RETURN_CODE; the reason is printed), 1 = failed.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import unittest

SKIP = 77
NO_DATA = ("no JAX_068 data at {} (the evaluation tests score its s2p peer DSM against its "
           "LiDAR)")
ARGS = None
TIMINGS = {}


def parse_arguments():
    parser = argparse.ArgumentParser()
    parser.add_argument("--eogs", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--data", required=True)
    arguments, rest = parser.parse_known_args()
    return arguments, rest


def start_qgis(profile_dir):
    """QgsApplication + Processing, as DESIGN.md section 4 describes; returns the app."""
    started = time.monotonic()
    os.environ["QT_QPA_PLATFORM"] = "offscreen"
    sys.path.insert(0, "/usr/share/qgis/python/plugins")
    from qgis.core import QgsApplication
    app = QgsApplication([], False, profile_dir)
    app.initQgis()
    from processing.core.Processing import Processing
    Processing.initialize()
    TIMINGS["qgis_start_s"] = time.monotonic() - started
    return app


class RecordingFeedback:
    """Builds a QgsProcessingFeedback that records progress and log lines, optionally
    cancelling once the progress reaches `cancel_at` percent."""

    @staticmethod
    def make(cancel_at=None):
        from qgis.core import QgsProcessingFeedback

        class Feedback(QgsProcessingFeedback):
            def __init__(self):
                super().__init__()
                self.progress_values = []  # while the algorithm runs (not while loading layers)
                self.loading_layers = False
                self.log = []
                self.progressChanged.connect(self._on_progress)

            def setProgressText(self, text):
                # Post-processing announces itself so; its own progress is not the tool's.
                self.loading_layers = self.loading_layers or text == "Loading resulting layers"
                super().setProgressText(text)

            def _on_progress(self, value):
                if not self.loading_layers:
                    self.progress_values.append(value)
                if cancel_at is not None and value >= cancel_at:
                    self.cancel()

            def pushInfo(self, info):
                self.log.append(info)
                super().pushInfo(info)

            def reportError(self, error, fatalError=False):
                self.log.append(error)
                super().reportError(error, fatalError)

        return Feedback()


class EogsProcessingScriptsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.jax = os.path.join(ARGS.data, "jax_068")
        if not os.path.isdir(cls.jax):
            raise unittest.SkipTest(NO_DATA.format(cls.jax))
        cls.truth = os.path.join(cls.jax, "truth", "JAX_068_DSM.tif")
        cls.peer_dsm = os.path.join(cls.jax, "peers", "s2p_6views_ba_dsm.tif")
        cls.work = tempfile.TemporaryDirectory(prefix="eogs_qgis_")

    @classmethod
    def tearDownClass(cls):
        cls.work.cleanup()

    def setUp(self):
        from qgis.core import QgsProject
        QgsProject.instance().clear()

    def evaluation_parameters(self, name, **overrides):
        folder = os.path.join(self.work.name, name)
        os.makedirs(folder)
        parameters = {
            "PRED": self.peer_dsm,
            "TRUTH": self.truth,
            "TRUTH_SRS": "EPSG:32617",
            "CLS": os.path.join(self.jax, "truth", "JAX_068_CLS.tif"),
            "MASK": os.path.join(self.jax, "truth", "JAX_068_tree_mask.png"),
            "REPORT": os.path.join(folder, "report.json"),
            "ERROR_MAP": os.path.join(folder, "error_map.tif"),
            "REGISTERED": os.path.join(folder, "registered.tif"),
        }
        parameters.update(overrides)
        return parameters

    @staticmethod
    def run_and_load(algorithm, parameters, feedback):
        """processing.run, then the GUI's post-processing (loading outputs with their styles)."""
        import processing
        from processing.gui.Postprocessing import handleAlgorithmResults
        return processing.run(
            algorithm, parameters, feedback=feedback,
            onFinish=lambda alg, context, fb: handleAlgorithmResults(alg, context, fb, False))

    def test_scripts_are_registered(self):
        from qgis.core import QgsApplication
        registry = QgsApplication.processingRegistry()
        for algorithm_id, name in (("script:evaluate_dsm", "Evaluate DSM against LiDAR"),
                                   ("script:reconstruct_dsm",
                                    "Reconstruct DSM from satellite images"),
                                   ("script:render_view", "Render training view")):
            algorithm = registry.algorithmById(algorithm_id)
            self.assertIsNotNone(algorithm, algorithm_id + " is not registered")
            self.assertEqual(algorithm.displayName(), name)

    def test_evaluation_scores_loads_and_styles_outputs(self):
        from qgis.core import QgsProject, QgsRasterLayer
        parameters = self.evaluation_parameters("evaluate")
        feedback = RecordingFeedback.make()
        started = time.monotonic()
        results = self.run_and_load("script:evaluate_dsm", parameters, feedback)
        TIMINGS["evaluate_run_s"] = time.monotonic() - started

        # The s2p peer DSM, DFC2019/EOGS protocol with the tree mask: MAE 1.52 m (data README);
        # 80.3 % of the truth cells kept by the mask have a prediction (79.1 % of all).
        self.assertEqual(results["HEADLINE"], "with_mask")
        self.assertAlmostEqual(results["MAE_M"], 1.52, delta=0.01)
        self.assertAlmostEqual(results["COMPLETENESS"], 0.803, delta=0.005)
        self.assertGreater(results["RMSE_M"], results["MAE_M"])
        with open(parameters["REPORT"], encoding="utf-8") as stream:
            report = json.load(stream)
        self.assertAlmostEqual(report["scores"]["with_mask"]["metrics"]["mae_m"],
                               results["MAE_M"], places=9)

        # GDAL progress parsed from stderr: intermediate values, increasing, ending at 100.
        values = feedback.progress_values
        self.assertTrue(any(0 < v < 100 for v in values), values)
        self.assertEqual(values, sorted(values))
        self.assertEqual(values[-1], 100)

        # The outputs as layers: valid, EPSG:32617, on the truth grid from its DFC2019 sidecar.
        with open(os.path.join(self.jax, "truth", "JAX_068_DSM.txt"), encoding="utf-8") as f:
            easting, northing, size, resolution = [float(v) for v in f.read().split()[:4]]
        for key in ("ERROR_MAP", "REGISTERED"):
            layer = QgsRasterLayer(results[key], key, "gdal")
            self.assertTrue(layer.isValid(), results[key])
            self.assertEqual(layer.crs().authid(), "EPSG:32617")
            extent = layer.extent()
            self.assertAlmostEqual(extent.xMinimum(), easting, places=3)
            self.assertAlmostEqual(extent.yMinimum(), northing, places=3)
            self.assertAlmostEqual(extent.xMaximum(), easting + size * resolution, places=3)
            self.assertAlmostEqual(extent.yMaximum(), northing + size * resolution, places=3)
            self.assertEqual((layer.width(), layer.height()), (int(size), int(size)))

        # Loaded into the project with the eogs styles.
        loaded = {}
        for layer in QgsProject.instance().mapLayers().values():
            loaded.setdefault(os.path.realpath(layer.source().split("|")[0]), []).append(layer)
        error_layers = loaded[os.path.realpath(results["ERROR_MAP"])]
        self.assertEqual(len(error_layers), 1)
        renderer = error_layers[0].renderer()
        self.assertEqual(renderer.type(), "singlebandpseudocolor")
        items = renderer.shader().rasterShaderFunction().colorRampItemList()
        self.assertEqual((items[0].value, items[-1].value), (-5.0, 5.0))  # fixed, symmetric
        dsm_layers = loaded[os.path.realpath(results["REGISTERED"])]
        self.assertEqual(sorted(layer.renderer().type() for layer in dsm_layers),
                         ["hillshade", "singlebandpseudocolor"])
        colour = [layer for layer in dsm_layers
                  if layer.renderer().type() == "singlebandpseudocolor"][0]
        hillshade = [layer for layer in dsm_layers if layer.renderer().type() == "hillshade"][0]
        order = [node.layerId() for node in QgsProject.instance().layerTreeRoot().findLayers()]
        self.assertLess(order.index(colour.id()), order.index(hillshade.id()),
                        "the semi-transparent colour ramp is drawn over the hillshade")
        self.assertLess(colour.renderer().opacity(), 1.0)
        ramp = colour.renderer().shader().rasterShaderFunction().colorRampItemList()
        # Rescaled from the style's 0..100 placeholder onto the DSM's 2-98 % heights (Jacksonville,
        # ellipsoidal heights of a few metres to a few tens of metres).
        self.assertNotEqual((ramp[0].value, ramp[-1].value), (0.0, 100.0))
        self.assertLess(ramp[0].value, ramp[-1].value)
        self.assertGreater(ramp[0].value, -60.0)
        self.assertLess(ramp[-1].value, 150.0)

    def test_failing_input_raises_with_the_tool_error_line(self):
        from qgis.core import QgsProcessingException
        # A keep mask of the wrong size: QGIS opens it, eogs refuses it.
        small_mask = os.path.join(self.work.name, "small_mask.tif")
        subprocess.run(["gdal_translate", "-q", "-outsize", "100", "100",
                        os.path.join(self.jax, "truth", "JAX_068_tree_mask.png"), small_mask],
                       check=True)
        parameters = self.evaluation_parameters("bad_mask", MASK=small_mask)
        direct = subprocess.run(
            [ARGS.eogs, "eval", self.peer_dsm, self.truth, "--truth-srs", "EPSG:32617",
             "--mask", small_mask], capture_output=True, text=True)
        self.assertEqual(direct.returncode, 2)
        error_line = [line for line in direct.stderr.splitlines() if line.startswith("ERROR")][-1]
        self.assertIn("mask", error_line)
        with self.assertRaises(QgsProcessingException) as caught:
            self.run_and_load("script:evaluate_dsm", parameters, RecordingFeedback.make())
        self.assertIn(error_line, str(caught.exception))
        self.assertIn("exit code 2", str(caught.exception))
        self.assertFalse(os.path.exists(parameters["ERROR_MAP"]))

    def test_missing_dsm_raises(self):
        from qgis.core import QgsProcessingException
        parameters = self.evaluation_parameters(
            "missing", PRED=os.path.join(self.work.name, "no_such_dsm.tif"))
        with self.assertRaises(QgsProcessingException) as caught:
            self.run_and_load("script:evaluate_dsm", parameters, RecordingFeedback.make())
        self.assertIn("PRED", str(caught.exception))

    def test_bad_executable_setting_raises(self):
        from qgis.core import QgsProcessingException, QgsSettings
        settings = QgsSettings()
        settings.setValue("eogs/executable", os.path.join(self.work.name, "not_eogs"))
        try:
            with self.assertRaises(QgsProcessingException) as caught:
                self.run_and_load("script:evaluate_dsm", self.evaluation_parameters("bad_exe"),
                                  RecordingFeedback.make())
        finally:
            settings.remove("eogs/executable")
        self.assertIn("not_eogs", str(caught.exception))
        self.assertIn("eogs/executable", str(caught.exception))

    def test_cancel_stops_the_tool(self):
        from qgis.core import QgsProcessingException
        parameters = self.evaluation_parameters("cancel")
        feedback = RecordingFeedback.make(cancel_at=1)
        with self.assertRaises(QgsProcessingException) as caught:
            self.run_and_load("script:evaluate_dsm", parameters, feedback)
        self.assertIn("cancelled", str(caught.exception))
        # Stopped before writing: eval writes its outputs after scoring (90 %).
        self.assertFalse(os.path.exists(parameters["ERROR_MAP"]))
        self.assertFalse(os.path.exists(parameters["REPORT"]))


class EogsRenderScriptTest(unittest.TestCase):
    """"Render training view" on a run trained for a few iterations on a small synthetic scene
    (eogs synth -> prepare -> train), so that it needs no data folder."""

    @classmethod
    def setUpClass(cls):
        started = time.monotonic()
        cls.work = tempfile.TemporaryDirectory(prefix="eogs_qgis_render_")
        scene = os.path.join(cls.work.name, "scene")
        manifest = os.path.join(cls.work.name, "scene.json")
        cls.run_dir = os.path.join(cls.work.name, "run")
        for command in (["synth", "-o", scene, "--size-m", "64", "--views", "3"],
                        ["prepare"] + sorted(
                            os.path.join(scene, "images", "SYN_00{}_PAN.ntf".format(i))
                            for i in (1, 2, 3)) + ["-o", manifest, "--height-range", "-5", "40"],
                        ["train", manifest, "-o", cls.run_dir, "--iterations", "3", "--mode",
                         "pan1", "--threads", "2"]):
            subprocess.run([ARGS.eogs] + command + ["-q"], check=True)
        TIMINGS["render_fixture_s"] = time.monotonic() - started

    @classmethod
    def tearDownClass(cls):
        cls.work.cleanup()

    def setUp(self):
        from qgis.core import QgsProject
        QgsProject.instance().clear()

    def test_nadir_render_loads_georeferenced_and_styled(self):
        from qgis.core import QgsProject, QgsRasterLayer
        folder = os.path.join(self.work.name, "nadir")
        results = EogsProcessingScriptsTest.run_and_load(
            "script:render_view",
            {"RUN_DIR": self.run_dir, "VIEW": "nadir", "PRODUCTS": [0, 1], "OUTPUT": folder},
            RecordingFeedback.make())
        self.assertEqual(sorted(os.path.basename(p) for p in results["LAYERS"]),
                         ["nadir_altitude.tif", "nadir_image.tif"])
        altitude = QgsRasterLayer(os.path.join(folder, "nadir_altitude.tif"), "a", "gdal")
        self.assertTrue(altitude.isValid())
        self.assertEqual(altitude.crs().authid(), "EPSG:32617")  # synth's scene: UTM 17N
        self.assertGreater(altitude.extent().width(), 60.0)  # the 64 m scene, in metres
        renderers = sorted(layer.renderer().type()
                           for layer in QgsProject.instance().mapLayers().values()
                           if layer.source().endswith("nadir_altitude.tif"))
        self.assertEqual(renderers, ["hillshade", "singlebandpseudocolor"])
        images = [layer for layer in QgsProject.instance().mapLayers().values()
                  if layer.source().endswith("nadir_image.tif")]
        self.assertEqual(len(images), 1)
        self.assertTrue(images[0].isValid())

    def test_unknown_view_raises_with_the_tool_error_line(self):
        from qgis.core import QgsProcessingException
        with self.assertRaises(QgsProcessingException) as caught:
            EogsProcessingScriptsTest.run_and_load(
                "script:render_view",
                {"RUN_DIR": self.run_dir, "VIEW": "NO_SUCH_VIEW",
                 "OUTPUT": os.path.join(self.work.name, "bad")},
                RecordingFeedback.make())
        message = str(caught.exception)
        self.assertIn("ERROR: render: no view 'NO_SUCH_VIEW'", message)
        self.assertIn("SYN_001_PAN", message)


class EogsReconstructScriptTest(unittest.TestCase):
    """"Reconstruct DSM from satellite images" (eogs run: prepare, train, DSMs, mesh, ortho,
    evaluation) on a small synthetic scene, shortened to a few training iterations, so that it
    needs no data folder: the products exist, the DSMs load in UTM with the eogs styles, the
    evaluation against the generated truth ran, and the tool's progress reaches QGIS."""

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.TemporaryDirectory(prefix="eogs_qgis_reconstruct_")
        cls.scene = os.path.join(cls.work.name, "scene")
        # The quickstart's scene: 8 dates are what prepare needs for its tie points.
        subprocess.run([ARGS.eogs, "synth", "-o", cls.scene, "--size-m", "128", "--gsd", "1",
                        "--views", "8", "--seed", "3", "-q"], check=True)

    @classmethod
    def tearDownClass(cls):
        from qgis.core import QgsProject
        QgsProject.instance().clear()  # release the loaded layers before their folder goes
        cls.work.cleanup()

    def setUp(self):
        from qgis.core import QgsProject
        QgsProject.instance().clear()

    def test_reconstruct_runs_the_main_job_and_loads_styled_products(self):
        from qgis.core import QgsProject
        folder = os.path.join(self.work.name, "out")
        images = [os.path.join(self.scene, "images", "SYN_00{}_PAN.ntf".format(i))
                  for i in range(1, 9)]
        feedback = RecordingFeedback.make()
        started = time.monotonic()
        results = EogsProcessingScriptsTest.run_and_load(
            "script:reconstruct_dsm",
            {"IMAGES": images, "PRESET": 0, "ITERATIONS": 30,
             "TRUTH": os.path.join(self.scene, "truth", "SYN_DSM.tif"), "OUTPUT": folder},
            feedback)
        TIMINGS["reconstruct_run_s"] = time.monotonic() - started
        self.assertEqual(results["RUN_REPORT"], os.path.join(folder, "run_report.json"))
        with open(results["RUN_REPORT"], encoding="utf-8") as stream:
            report = json.load(stream)
        kinds = {product["kind"] for product in report["products"]}
        for kind in ("dsm", "mesh_ply", "mesh_glb", "orthophoto", "eval_report", "error_map"):
            self.assertIn(kind, kinds)
        with open(os.path.join(folder, "train", "train_report.json"), encoding="utf-8") as f:
            self.assertEqual(json.load(f)["iterations"], 30)  # ITERATIONS reached the tool
        with open(os.path.join(folder, "eval", "dsm_report.json"), encoding="utf-8") as f:
            evaluation = json.load(f)
        self.assertTrue(evaluation["prediction"]["path"].endswith("dsm.tif"))
        self.assertEqual(evaluation["truth"]["crs"], "EPSG:32617")
        self.assertGreater(evaluation["scores"]["without_mask"]["pixels"]["scored"], 10000)

        values = feedback.progress_values
        self.assertTrue(any(0 < v < 100 for v in values), values)
        self.assertEqual(values, sorted(values))
        self.assertEqual(values[-1], 100)

        loaded = {}
        for layer in QgsProject.instance().mapLayers().values():
            loaded.setdefault(os.path.basename(layer.source().split("|")[0]), []).append(layer)
        for name in ("dsm.tif", "dsm_nadir.tif"):
            layers = loaded[name]
            self.assertEqual(sorted(layer.renderer().type() for layer in layers),
                             ["hillshade", "singlebandpseudocolor"], name)
            for layer in layers:
                self.assertTrue(layer.isValid(), name)
                self.assertEqual(layer.crs().authid(), "EPSG:32617")  # synth's UTM zone
                self.assertGreater(layer.extent().width(), 50.0)  # the 64 m scene, in metres
        self.assertEqual([layer.renderer().type() for layer in loaded["dsm_error.tif"]],
                         ["singlebandpseudocolor"])
        self.assertIn("ortho.tif", loaded)

    def test_one_image_raises(self):
        from qgis.core import QgsProcessingException
        with self.assertRaises(QgsProcessingException) as caught:
            EogsProcessingScriptsTest.run_and_load(
                "script:reconstruct_dsm",
                {"IMAGES": [os.path.join(self.scene, "images", "SYN_001_PAN.ntf")],
                 "OUTPUT": os.path.join(self.work.name, "one")},
                RecordingFeedback.make())
        self.assertIn("expected at least 2 views", str(caught.exception))


def register_scripts():
    """As a user would: qgis-scripts/ as the Processing scripts folder, eogs from the
    environment (the QGIS setting stays unset)."""
    from qgis.core import QgsApplication, QgsSettings
    from processing.core.ProcessingConfig import ProcessingConfig
    started = time.monotonic()
    QgsSettings().remove("eogs/executable")
    os.environ["EOGS_EXECUTABLE"] = ARGS.eogs
    ProcessingConfig.setSettingValue("SCRIPTS_FOLDERS", os.path.join(ARGS.source, "qgis-scripts"))
    QgsApplication.processingRegistry().providerById("script").refreshAlgorithms()
    TIMINGS["register_scripts_s"] = time.monotonic() - started


def main():
    global ARGS
    ARGS, rest = parse_arguments()
    with tempfile.TemporaryDirectory(prefix="eogs_qgis_profile_") as profile:
        app = start_qgis(profile)
        register_scripts()
        program = unittest.main(argv=[sys.argv[0]] + rest, exit=False, verbosity=2)
        app.exitQgis()
    print("timings: " + ", ".join("{} {:.2f}".format(k, v) for k, v in TIMINGS.items()))
    if not program.result.wasSuccessful():
        return 1
    if program.result.skipped:
        # The JAX_068 part did not run: report the whole test as skipped, saying why.
        print("SKIPPED: " + "; ".join(sorted({reason for _, reason in program.result.skipped})))
        return SKIP
    return 0


if __name__ == "__main__":
    sys.exit(main())
