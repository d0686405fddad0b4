"""Opens odem's snapshots.xdmf with ParaView's own XDMF reader (pvbatch) and prints what it
found, then renders the last time step coloured by speed into a PNG:

    xvfb-run -a -s "-screen 0 1024x768x24" pvbatch tests/paraview/open_snapshots.py RUN_DIR OUT.png

Prints one line per check: `points N`, `arrays NAME,...`, `times T0,T1,...`, `png W H`.
"""
import sys

from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetAnimationScene, Render,
                             SaveScreenshot, Show, UpdatePipeline, XDMFReader)
from paraview import servermanager

run_dir, png = sys.argv[1], sys.argv[2]
reader = XDMFReader(registrationName="odem", FileNames=[run_dir + "/snapshots.xdmf"])
times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
UpdatePipeline(time=times[-1], proxy=reader)
data = servermanager.Fetch(reader)
block = data
# the XDMF of a temporal collection gives one grid per time step; Fetch returns the current one
if hasattr(data, "GetNumberOfBlocks") and data.GetNumberOfBlocks():
    block = data.GetBlock(0)
print("points", block.GetNumberOfPoints())
pd = block.GetPointData()
print("arrays", ",".join(sorted(pd.GetArrayName(k) for k in range(pd.GetNumberOfArrays()))))
print("times", ",".join("%.6g" % t for t in times))

view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [800, 600]
display = Show(reader, view)
display.SetRepresentationType("Point Gaussian")  # a sphere of the grain's radius per point
display.ShaderPreset = "Sphere"
display.ScaleByArray = 1
display.SetScaleArray = ["POINTS", "radius"]
display.UseScaleFunction = 0
display.GaussianRadius = 1.0
names = [pd.GetArrayName(k) for k in range(pd.GetNumberOfArrays())]
velocity = next((n for n in names if n.lower().startswith("velocity")), None)
if velocity:
    ColorBy(display, ("POINTS", velocity, "Magnitude"))
view.CameraPosition = [0.03, -0.05, 0.03]
view.CameraFocalPoint = [0.0, 0.0, 0.002]
view.CameraViewUp = [0.0, 0.0, 1.0]
view.ResetCamera()
GetAnimationScene().AnimationTime = times[-1]
Render(view)
SaveScreenshot(png, view, ImageResolution=[800, 600])
import vtk  # noqa: E402 (after paraview.simple, which loads it)
r = vtk.vtkPNGReader()
r.SetFileName(png)
r.Update()
dims = r.GetOutput().GetDimensions()
print("png", dims[0], dims[1])
