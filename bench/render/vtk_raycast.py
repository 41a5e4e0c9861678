#!/usr/bin/python3
"""VTK's CPU ray caster (vtkFixedPointVolumeRayCastMapper) on the scene skelnav-render-bench wrote:
same volume (SCENE.mha), camera, image size, sample distance and transfer function (colour and
opacity points, opacity unit distance, Phong ambient/diffuse/specular with VTK's headlight).

    xvfb-run -a /usr/bin/python3 vtk_raycast.py DIR/SCENE.json --sizes 512,256 --runs 5 --threads 2

Prints "vtk SCENE SIZE full MEDIAN_MS FPS" per size; writes DIR/SCENE_vtk_SIZE.png.
The first render of each size (which also computes VTK's gradient tables) is a warm-up."""
import argparse
import json
import os
import statistics
import sys
import time

import vtk


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene_json")
    ap.add_argument("--sizes", default="512,256")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    with open(a.scene_json) as f:
        scene = json.load(f)
    folder = os.path.dirname(os.path.abspath(a.scene_json))
    reader = vtk.vtkMetaImageReader()
    reader.SetFileName(os.path.join(folder, scene["volume"]))
    reader.Update()

    tf = scene["transfer"]
    colour = vtk.vtkColorTransferFunction()
    opacity = vtk.vtkPiecewiseFunction()
    for hu, r, g, b, op in tf["points"]:
        colour.AddRGBPoint(hu, r, g, b)
        opacity.AddPoint(hu, op)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(colour)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(tf["unit_distance_mm"])
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOn()
    prop.SetAmbient(tf["ambient"])
    prop.SetDiffuse(tf["diffuse"])
    prop.SetSpecular(tf["specular"])
    prop.SetSpecularPower(tf["specular_power"])

    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputConnection(reader.GetOutputPort())
    mapper.SetNumberOfThreads(a.threads)
    mapper.AutoAdjustSampleDistancesOff()
    mapper.SetSampleDistance(scene["sample_step_mm"])
    mapper.SetInteractiveSampleDistance(scene["sample_step_mm"])
    mapper.SetImageSampleDistance(1.0)
    mapper.LockSampleDistanceToInputSpacingOff()
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)

    renderer = vtk.vtkRenderer()
    renderer.AddVolume(volume)
    renderer.SetBackground(0, 0, 0)
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.AddRenderer(renderer)
    cam = renderer.GetActiveCamera()
    c = scene["camera"]
    cam.SetPosition(*c["position_mm"])
    cam.SetFocalPoint(*c["focal_point_mm"])
    cam.SetViewUp(*c["up"])
    cam.SetViewAngle(c["fov_deg"])
    cam.SetClippingRange(0.1, 2000.0)
    renderer.ResetCameraClippingRange = lambda *args: None  # keep the near plane at the eye

    for size in [int(s) for s in a.sizes.split(",")]:
        window.SetSize(size, size)
        cam.SetClippingRange(0.1, 2000.0)
        window.Render()  # warm-up
        times, cpu = [], []
        for _ in range(a.runs):
            volume.Modified()
            cam.SetClippingRange(0.1, 2000.0)
            t0 = time.perf_counter()
            c0 = time.process_time()  # all threads of the process
            window.Render()
            times.append((time.perf_counter() - t0) * 1000.0)
            cpu.append((time.process_time() - c0) * 1000.0)
        med = statistics.median(times)
        med_cpu = statistics.median(cpu)
        # Columns as skelnav-render-bench: wall_ms wall_fps cpu_ms cpu_fps (= threads * 1000 / cpu_ms)
        print("vtk %s %d full %.2f %.2f %.2f %.2f" % (scene["scene"], size, med, 1000.0 / med, med_cpu,
                                                    a.threads * 1000.0 / med_cpu))
        sys.stdout.flush()
        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(window)
        grab.ReadFrontBufferOff()
        grab.Update()
        writer = vtk.vtkPNGWriter()
        writer.SetFileName(os.path.join(folder, "%s_vtk_%d.png" % (scene["scene"], size)))
        writer.SetInputConnection(grab.GetOutputPort())
        writer.Write()


if __name__ == "__main__":
    main()
