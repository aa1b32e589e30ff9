"""A ParaView picture of a demlab run's crack pattern, from its --vtk files (pvpython).

Usage: xvfb-run -a pvpython tools/paraview_cracks.py DIR NAME STEP OUT.png
The spheres of the back half (a clip through the axis) as glyphs coloured by damage, their
broken bonds as points coloured by mode (tension red, shear blue), the platens and outline."""
import sys

from paraview.simple import *  # noqa: F401,F403 (ParaView's scripting API)

d, name, step, out = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
f = lambda layer: f"{d}/{name}_{layer}_{step:08d}.vtp"

spheres = XMLPolyDataReader(FileName=[f("spheres")])
cracks = XMLPolyDataReader(FileName=[f("cracks")])
walls = XMLPolyDataReader(FileName=[f("walls")])

view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [1100, 1200]
view.Background = [1, 1, 1]
view.OrientationAxesVisibility = 0
try:
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass

# The half of the specimen behind a plane through its axis, spheres at their radii.
clip = Clip(Input=spheres)
clip.ClipType = "Plane"
clip.ClipType.Origin = [0, 0, 0]
clip.ClipType.Normal = [0, -1, 0]
glyph = Glyph(Input=clip, GlyphType="Sphere")
glyph.ScaleArray = ["POINTS", "radius"]
glyph.ScaleFactor = 2.0
glyph.GlyphMode = "All Points"
glyph.GlyphType.ThetaResolution = 12
glyph.GlyphType.PhiResolution = 8
gd = Show(glyph, view)
ColorBy(gd, ("POINTS", "damage"))
lut = GetColorTransferFunction("damage")
lut.ApplyPreset("Viridis (matplotlib)", True)
lut.RescaleTransferFunction(0.0, 1.0)
bar = GetScalarBar(lut, view)
bar.Title = "bond damage"
bar.ComponentTitle = ""
bar.TitleColor = [0, 0, 0]
bar.LabelColor = [0, 0, 0]
gd.SetScalarBarVisibility(view, True)

# Broken bonds of the same half, as points: mode 1 tension, 2 shear.
crack_clip = Clip(Input=cracks)
crack_clip.ClipType = "Plane"
crack_clip.ClipType.Origin = [0, 0, 0]
crack_clip.ClipType.Normal = [0, -1, 0]
cd = Show(crack_clip, view)
cd.SetRepresentationType("Points")
cd.PointSize = 5
cd.RenderPointsAsSpheres = 1
ColorBy(cd, ("POINTS", "mode"))
mlut = GetColorTransferFunction("mode")
mlut.InterpretValuesAsCategories = 1
mlut.Annotations = ["1", "tension", "2", "shear"]
mlut.IndexedColors = [0.85, 0.15, 0.1, 0.1, 0.35, 0.9]
mbar = GetScalarBar(mlut, view)
mbar.Title = "broken bonds"
mbar.ComponentTitle = ""
mbar.TitleColor = [0, 0, 0]
mbar.LabelColor = [0, 0, 0]
cd.SetScalarBarVisibility(view, True)

wd = Show(walls, view)
wd.DiffuseColor = [0.35, 0.35, 0.35]
wd.AmbientColor = [0.35, 0.35, 0.35]
wd.Opacity = 0.35

view.CameraPosition = [0.12, -0.2, 0.06]
view.CameraFocalPoint = [0, 0, 0.0254]
view.CameraViewUp = [0, 0, 1]
view.ResetCamera()
cam = GetActiveCamera()
cam.Zoom(1.25)
text = Text(Text=f"{name}, step {step}: damage (back half) and broken bonds (ParaView)")
td = Show(text, view)
td.Color = [0, 0, 0]
td.FontSize = 14
td.WindowLocation = "Upper Center"
SaveScreenshot(out, view, ImageResolution=[1100, 1200])
