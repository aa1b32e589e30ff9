"""Read demlab's ParaView output back with VTK's own reader and print what it holds as JSON.

Usage: python3 read_vtk.py DIR NAME
For every DataSet of NAME.pvd (parsed as XML: VTK has no .pvd reader, ParaView's is a
plug-in), read the file with vtkXMLGenericDataObjectReader and report its points, cells,
arrays and a few values."""
import json
import sys
import xml.etree.ElementTree as ET

import vtk

d, name = sys.argv[1], sys.argv[2]
out = {"collections": {}, "frames": []}
for pvd in (name + ".pvd", name + "_by_strain.pvd"):
    root = ET.parse(f"{d}/{pvd}").getroot()
    out["collections"][pvd] = [
        (float(e.get("timestep")), e.get("group"), e.get("file")) for e in root.iter("DataSet")
    ]
for timestep, group, file in out["collections"][name + ".pvd"]:
    r = vtk.vtkXMLGenericDataObjectReader()
    r.SetFileName(f"{d}/{file}")
    r.Update()
    data = r.GetOutput()
    frame = {
        "file": file,
        "group": group,
        "class": data.GetClassName(),
        "points": data.GetNumberOfPoints(),
        "cells": data.GetNumberOfCells(),
        "lines": data.GetNumberOfLines(),
        "verts": data.GetNumberOfVerts(),
        "polys": data.GetNumberOfPolys(),
        "point_arrays": {},
        "cell_arrays": {},
        "field": {},
    }
    for kind, arrays in (("point_arrays", data.GetPointData()), ("cell_arrays", data.GetCellData())):
        for k in range(arrays.GetNumberOfArrays()):
            a = arrays.GetArray(k)
            n, c = a.GetNumberOfTuples(), a.GetNumberOfComponents()
            values = [a.GetComponent(i, j) for i in range(n) for j in range(c)]
            frame[kind][a.GetName()] = {
                "tuples": n,
                "components": c,
                "first": [a.GetComponent(0, j) for j in range(c)] if n else None,
                "sum": sum(values),
                "max": max(values) if values else 0.0,
            }
    fd = data.GetFieldData()
    for k in range(fd.GetNumberOfArrays()):
        a = fd.GetArray(k)
        frame["field"][a.GetName()] = float(a.GetTuple1(0))
    if data.GetNumberOfPoints():
        frame["first_point"] = list(data.GetPoint(0))
    out["frames"].append(frame)
print(json.dumps(out))
