"""The standard damage view of a brittle run: the particles on the symmetry plane of a half
model, coloured by damage with a perceptually uniform map, at the last frame (or the frame
nearest --time), saved as a PNG.

    pvpython host/paraview/damage_view.py out/default/particles.pvd damage.png
    pvpython host/paraview/damage_view.py RUN/particles.pvd view.png --time 2e-6 --axis x

The symmetry plane is the lowest coordinate of the data along --axis (x: the plane x = 0 of
the default and the paper's scenes, their `boundary.x_min = "symmetric"` face). The particles
are points (one vertex cell each), so a plane cuts none of them: the view keeps the particles
within --depth of the plane (default: one particle spacing, from the volumes) and looks at
them along the plane's normal. Uses only paraview.simple.
"""

import argparse

from paraview.simple import (
    ApplyPreset,
    Clip,
    ColorBy,
    GetActiveViewOrCreate,
    GetAnimationScene,
    GetColorTransferFunction,
    OpenDataFile,
    Render,
    SaveScreenshot,
    Show,
)

AXES = {"x": 0, "y": 1, "z": 2}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("pvd", help="particles.pvd of a run folder")
    ap.add_argument("png", help="screenshot to write")
    ap.add_argument("--axis", choices=sorted(AXES), default="x",
                    help="normal of the symmetry plane (default x)")
    ap.add_argument("--depth", type=float, default=None,
                    help="thickness of the slab kept next to the plane [m] "
                         "(default: one particle spacing)")
    ap.add_argument("--time", type=float, default=None,
                    help="simulated time of the frame [s] (default: the last frame)")
    ap.add_argument("--size", type=int, nargs=2, default=[1600, 1200],
                    help="image size in pixels")
    a = ap.parse_args()

    reader = OpenDataFile(a.pvd)
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    t = times[-1] if a.time is None else min(times, key=lambda x: abs(x - a.time))
    scene = GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = t
    reader.UpdatePipeline(t)

    k = AXES[a.axis]
    bounds = reader.GetDataInformation().GetBounds()
    depth = a.depth
    if depth is None:
        # one particle spacing: the cube root of the largest particle volume
        depth = reader.PointData["volume"].GetRange()[1] ** (1.0 / 3.0)
    plane = bounds[2 * k]

    # keep the particles with coordinate < plane + depth along the axis (whole cells)
    slab = Clip(Input=reader)
    slab.ClipType = "Plane"
    normal = [0.0, 0.0, 0.0]
    normal[k] = 1.0
    origin = [0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3]),
              0.5 * (bounds[4] + bounds[5])]
    origin[k] = plane + depth
    slab.ClipType.Origin = origin
    slab.ClipType.Normal = normal
    slab.Invert = 1
    slab.Crinkleclip = 1

    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = a.size
    view.OrientationAxesVisibility = 1
    shown = Show(slab, view)
    shown.SetRepresentationType("Points")
    shown.PointSize = 4
    shown.RenderPointsAsSpheres = 1
    ColorBy(shown, ("POINTS", "damage"))
    lut = GetColorTransferFunction("damage")
    ApplyPreset(lut, "Viridis (matplotlib)", True)
    lut.RescaleTransferFunction(0.0, 1.0)
    shown.SetScalarBarVisibility(view, True)

    # look at the plane along its normal, from the outside (the low side)
    centre = list(origin)
    centre[k] = plane
    extent = max(bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4])
    position = list(centre)
    position[k] = plane - 3.0 * extent
    view.CameraPosition = position
    view.CameraFocalPoint = centre
    view.CameraViewUp = [0.0, 0.0, 1.0] if k != 2 else [0.0, 1.0, 0.0]
    view.ResetCamera()
    Render(view)
    SaveScreenshot(a.png, view, ImageResolution=a.size)
    print("wrote %s (t = %.4g s, %s plane at %.4g m, slab %.3g m)" % (a.png, t, a.axis, plane, depth))


if __name__ == "__main__":
    main()
