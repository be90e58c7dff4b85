<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>
<!-- eval error map (registered prediction - truth, m): diverging ramp, fixed -5..+5 m, white at 0 -->
<qgis version="3.22.16" styleCategories="AllStyleCategories" hasScaleBasedVisibilityFlag="0" minScale="1e+08" maxScale="0">
  <pipe>
    <rasterrenderer type="singlebandpseudocolor" band="1" opacity="1" alphaBand="-1" classificationMin="-5" classificationMax="5" nodataColor="">
      <rasterTransparency/>
      <minMaxOrigin>
        <limits>None</limits>
        <extent>WholeRaster</extent>
        <statAccuracy>Estimated</statAccuracy>
        <cumulativeCutLower>0.02</cumulativeCutLower>
        <cumulativeCutUpper>0.98</cumulativeCutUpper>
        <stdDevFactor>2</stdDevFactor>
      </minMaxOrigin>
      <rastershader>
        <colorrampshader colorRampType="INTERPOLATED" classificationMode="1" minimumValue="-5" maximumValue="5" clip="0" labelPrecision="1">
          <item alpha="255" value="-5" label="-5 m" color="#053061"/>
          <item alpha="255" value="-2.5" label="-2.5 m" color="#4393c3"/>
          <item alpha="255" value="-0.5" label="-0.5 m" color="#f7f7f7"/>
          <item alpha="255" value="0.5" label="0.5 m" color="#f7f7f7"/>
          <item alpha="255" value="2.5" label="2.5 m" color="#d6604d"/>
          <item alpha="255" value="5" label="5 m" color="#67001f"/>
        </colorrampshader>
      </rastershader>
    </rasterrenderer>
    <brightnesscontrast brightness="0" contrast="0" gamma="1"/>
    <huesaturation saturation="0" grayscaleMode="0" colorizeOn="0" colorizeStrength="100" colorizeRed="255" colorizeGreen="128" colorizeBlue="128"/>
    <rasterresampler maxOversampling="2"/>
    <resamplingStage>resamplingFilter</resamplingStage>
  </pipe>
  <blendMode>0</blendMode>
</qgis>
