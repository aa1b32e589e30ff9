"""A distributed run's ParaView pieces read back by VTK's parallel reader against one process's
files (tests/mpi.rs): every layer of each frame the same cells, the same arrays value for value,
and the same points (the bonds' pieces carry two points a bond, so their points are not compared).

usage: compare_vtk_pieces.py ONE_PROCESS_DIR PIECES_DIR NAME STEP...
"""
import sys
import vtk


def read(path):
    r = vtk.vtkXMLPPolyDataReader() if path.endswith(".pvtp") else vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def values(arr):
    c = arr.GetNumberOfComponents()
    return [arr.GetComponent(i, j) for i in range(arr.GetNumberOfTuples()) for j in range(c)]


one, many, name = sys.argv[1], sys.argv[2], sys.argv[3]
for layer in ["spheres", "bonds", "cracks", "crack_discs", "events", "walls"]:
    for step in sys.argv[4:]:
        a = read(f"{one}/{name}_{layer}_{step}.vtp")
        b = read(f"{many}/{name}_{layer}_{step}.pvtp")
        assert a.GetNumberOfCells() == b.GetNumberOfCells(), (layer, step, a.GetNumberOfCells(), b.GetNumberOfCells())
        for kind in ("point", "cell"):
            da = a.GetPointData() if kind == "point" else a.GetCellData()
            db = b.GetPointData() if kind == "point" else b.GetCellData()
            for k in range(da.GetNumberOfArrays()):
                array = da.GetArrayName(k)
                assert db.GetArray(array) is not None, (layer, step, array, "missing")
                assert values(da.GetArray(array)) == values(db.GetArray(array)), (layer, step, array)
        if layer != "bonds":
            assert values(a.GetPoints().GetData()) == values(b.GetPoints().GetData()), (layer, step, "points")
        print(f"{layer} {step}: {a.GetNumberOfCells()} cells the same")
