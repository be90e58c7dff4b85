"""Shared helpers of the eogs QGIS Processing scripts (not an algorithm itself).

Finds the eogs executable, runs it with GDAL-style progress parsed into the Processing
feedback, stops it on cancel, turns a failure into a QgsProcessingException carrying the tool's
ERROR line, and loads outputs with the .qml styles of the styles/ folder beside this file.

The executable is, in this order: the QGIS setting "eogs/executable" (Settings > Options >
Advanced, or QgsSettings().setValue("eogs/executable", PATH) in the Python console), the
environment variable EOGS_EXECUTABLE, then "eogs" on PATH.
"""

import os
import queue
import re
import shutil
import subprocess
import threading
import time

from qgis.core import (
    QgsProcessingContext,
    QgsProcessingException,
    QgsProcessingLayerPostProcessorInterface,
    QgsRasterBandStats,
    QgsRasterLayer,
    QgsSettings,
)

SETTING_KEY = "eogs/executable"
ENV_VAR = "EOGS_EXECUTABLE"
STYLES_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "styles")

# A line of GDAL's terminal progress as it grows: "0...10...20" ... "100 - done."
_PROGRESS_LINE = re.compile(r"^\d[\d.]*( - done\.)?$")

# Post-processors of the outputs being loaded: QGIS keeps only a C++ pointer to them, so Python
# must hold them until the layers are loaded (after the algorithm returns).
_POST_PROCESSORS = []


def eogs_executable():
    """The eogs binary to run; raises QgsProcessingException saying how to set it."""
    configured = QgsSettings().value(SETTING_KEY, "", type=str)
    for candidate, source in ((configured, "setting " + SETTING_KEY),
                              (os.environ.get(ENV_VAR, ""), "environment " + ENV_VAR)):
        if candidate:
            if os.path.isfile(candidate) and os.access(candidate, os.X_OK):
                return candidate
            raise QgsProcessingException(
                "eogs: the executable '{}' (from the {}) is not an executable file".format(
                    candidate, source))
    found = shutil.which("eogs")
    if found:
        return found
    raise QgsProcessingException(
        "eogs: executable not found; set the QGIS setting '{}' or the environment variable {} "
        "to the eogs binary, or put eogs on PATH".format(SETTING_KEY, ENV_VAR))


def progress_percent(line):
    """Percent (0..100) shown by a partial GDAL progress line, or None if it is not one.

    The numbers are tens; each dot after the last number adds 2.5 %.
    """
    if _PROGRESS_LINE.match(line) is None:
        return None
    if line.endswith(" - done."):
        return 100.0
    last_number = re.findall(r"\d+", line)[-1]
    trailing_dots = len(line) - len(line.rstrip("."))
    return min(100.0, float(last_number) + 2.5 * trailing_dots)


def _pump(stream, tag, sink):
    """Copies `stream` into `sink` as (tag, text) chunks, then (tag, None) at end of file."""
    while True:
        chunk = stream.read1(4096) if hasattr(stream, "read1") else stream.read(1)
        if not chunk:
            break
        sink.put((tag, chunk.decode("utf-8", errors="replace")))
    sink.put((tag, None))


def run_eogs(arguments, feedback, poll_seconds=0.1):
    """Runs `eogs ARGUMENTS...`; returns its stdout text.

    GDAL progress on stderr drives feedback.setProgress; other stderr lines go to the log.
    Cancelling in QGIS terminates the process (killed after 5 s) and raises. A non-zero exit
    raises QgsProcessingException with the tool's ERROR line (or its last stderr line).
    Reading happens on threads; every feedback call happens on the calling thread.
    """
    command = [eogs_executable()] + [str(a) for a in arguments]
    feedback.pushCommandInfo(" ".join(_quote(a) for a in command))
    process = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE)
    chunks = queue.Queue()
    readers = [threading.Thread(target=_pump, args=(process.stdout, "out", chunks), daemon=True),
               threading.Thread(target=_pump, args=(process.stderr, "err", chunks), daemon=True)]
    for reader in readers:
        reader.start()

    stdout_parts = []
    stderr_lines = []
    partial = {"out": "", "err": ""}
    open_streams = 2
    cancelled = False
    while open_streams > 0:
        if feedback.isCanceled() and not cancelled:
            cancelled = True
            _stop(process)
        try:
            tag, text = chunks.get(timeout=poll_seconds)
        except queue.Empty:
            continue
        if text is None:
            open_streams -= 1
            text = "\n" if partial[tag] else ""
        if tag == "out":
            stdout_parts.append(text)
        partial[tag] += text
        *complete, partial[tag] = partial[tag].split("\n")
        for line in complete:
            if tag == "out":
                feedback.pushConsoleInfo(line)
            elif progress_percent(line) is None and line:
                stderr_lines.append(line)
                feedback.pushInfo(line)
        if tag == "err":
            percent = progress_percent(partial["err"])
            if percent is not None:
                feedback.setProgress(percent)
    return_code = process.wait()
    for reader in readers:
        reader.join()
    process.stdout.close()
    process.stderr.close()
    if cancelled or feedback.isCanceled():
        raise QgsProcessingException("eogs {}: cancelled".format(arguments[0]))
    if return_code != 0:
        errors = [line for line in stderr_lines if line.startswith("ERROR")]
        reason = errors[-1] if errors else (stderr_lines[-1] if stderr_lines else "no message")
        raise QgsProcessingException(
            "eogs {} failed (exit code {}): {}".format(arguments[0], return_code, reason))
    feedback.setProgress(100)
    return "".join(stdout_parts)


def _stop(process):
    process.terminate()
    try:
        process.wait(timeout=5)
    except subprocess.TimeoutExpired:
        process.kill()


def _quote(argument):
    return "'{}'".format(argument) if re.search(r"\s", argument) else argument


def style_path(name):
    """Absolute path of styles/NAME.qml."""
    return os.path.join(STYLES_DIR, name + ".qml")


class StylePostProcessor(QgsProcessingLayerPostProcessorInterface):
    """Applies a .qml style to a loaded output; pseudocolor ramps are rescaled to the layer's
    2-98 % range unless the style is absolute (the error map's fixed +-range). A colour ramp
    layer is kept right above the hillshade layer of the same file in the layer tree."""

    def __init__(self, style, rescale):
        super().__init__()
        self.style = style
        self.rescale = rescale

    def postProcessLayer(self, layer, context, feedback):
        path = style_path(self.style)
        if not os.path.isfile(path):
            feedback.reportError("eogs: style {} not found; the layer keeps the default "
                                 "style".format(path))
            return
        message, ok = layer.loadNamedStyle(path)
        if not ok:
            feedback.reportError("eogs: cannot apply style {}: {}".format(path, message))
            return
        if self.rescale:
            rescale_pseudocolor(layer)
        layer.triggerRepaint()
        stack_colour_above_hillshade(context.project(), layer.source())


def stack_colour_above_hillshade(project, source):
    """Moves the pseudocolor layer of `source` right above its hillshade layer (once both are
    in the layer tree), so that the semi-transparent ramp shades with the relief."""
    if project is None:
        return
    root = project.layerTreeRoot()
    nodes = {}
    for node in root.findLayers():
        layer = node.layer()
        if layer is not None and layer.source() == source and layer.renderer() is not None:
            nodes[layer.renderer().type()] = node
    colour, hillshade = nodes.get("singlebandpseudocolor"), nodes.get("hillshade")
    if colour is None or hillshade is None or colour.parent() is not hillshade.parent():
        return
    parent = colour.parent()
    siblings = parent.children()
    if siblings.index(colour) < siblings.index(hillshade):
        return
    parent.insertChildNode(siblings.index(hillshade), colour.clone())
    parent.removeChildNode(colour)


def rescale_pseudocolor(layer):
    """Maps the style's colour ramp items linearly onto the band's 2-98 % cumulative range."""
    renderer = layer.renderer()
    if renderer is None or renderer.type() != "singlebandpseudocolor":
        return
    provider = layer.dataProvider()
    low, high = provider.cumulativeCut(1, 0.02, 0.98, layer.extent(), 250000)
    if not (high > low):
        stats = provider.bandStatistics(1, QgsRasterBandStats.Min | QgsRasterBandStats.Max)
        low, high = stats.minimumValue, stats.maximumValue
    if not (high > low):
        return
    shader_function = renderer.shader().rasterShaderFunction()
    items = shader_function.colorRampItemList()
    if len(items) < 2:
        return
    old_low, old_high = items[0].value, items[-1].value
    span = (old_high - old_low) or 1.0
    for item in items:
        item.value = low + (item.value - old_low) / span * (high - low)
        item.label = "{:.1f}".format(item.value)
    shader_function.setColorRampItemList(items)
    shader_function.setMinimumValue(low)
    shader_function.setMaximumValue(high)
    renderer.setClassificationMin(low)
    renderer.setClassificationMax(high)


def load_styled_raster(path, name, styles, context, output_name="", rescale=True):
    """Loads raster `path` into the project when the algorithm completes, once per style (e.g.
    "dsm_colour" and "dsm_hillshade": a semi-transparent colour ramp over a hillshade). Each is
    its own layer object, so that QGIS does not merge them by their common source; the plain
    layer QGIS would load for the output parameter is replaced by these."""
    pending = context.layersToLoadOnCompletion()
    if path in pending:
        del pending[path]
        context.setLayersToLoadOnCompletion(pending)
    for style in styles:
        processor = StylePostProcessor(style, rescale)
        _POST_PROCESSORS.append(processor)
        del _POST_PROCESSORS[:-64]
        label = name if len(styles) == 1 else "{} ({})".format(name, style.split("_")[-1])
        layer = QgsRasterLayer(path, label, "gdal")
        if not layer.isValid():
            raise QgsProcessingException("eogs: cannot open the output {}".format(path))
        context.temporaryLayerStore().addMapLayer(layer)
        details = QgsProcessingContext.LayerDetails(label, context.project(), output_name)
        details.setPostProcessor(processor)
        context.addLayerToLoadOnCompletion(layer.id(), details)


def load_raster(path, name, context, output_name=""):
    """Loads raster `path` with QGIS's default style when the algorithm completes."""
    if not context.willLoadLayerOnCompletion(path):
        context.addLayerToLoadOnCompletion(
            path, QgsProcessingContext.LayerDetails(name, context.project(), output_name))
