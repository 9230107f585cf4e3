"""Reads a CGNS file with VTK's own CGNS reader (Debian's python3-vtk9, run as /usr/bin/python3:
its VTK links OpenMPI, so it never enters our processes) and prints what a ParaView user would
see: the volume's nodes and cells by VTK cell type, then each boundary patch by name.

    /usr/bin/python3 tests/vtk_cgns.py mesh.cgns
    volume 10718 nodes tets 53286
    patch farfield triangles 1088
"""
import sys

from vtkmodules.vtkCommonDataModel import vtkMultiBlockDataSet
from vtkmodules.vtkIOCGNSReader import vtkCGNSReader

KINDS = {10: "tets", 5: "triangles"}


def leaves(block, path):
    if isinstance(block, vtkMultiBlockDataSet):
        for i in range(block.GetNumberOfBlocks()):
            name = block.GetMetaData(i).Get(vtkMultiBlockDataSet.NAME()) if block.HasMetaData(i) else ""
            yield from leaves(block.GetBlock(i), path + [name])
    elif block is not None:
        yield path, block


def cells_by_kind(grid):
    counts = {}
    for c in range(grid.GetNumberOfCells()):
        kind = KINDS.get(grid.GetCellType(c), "type-%d" % grid.GetCellType(c))
        counts[kind] = counts.get(kind, 0) + 1
    return " ".join("%s %d" % item for item in sorted(counts.items()))


reader = vtkCGNSReader()
reader.SetFileName(sys.argv[1])
reader.UpdateInformation()
reader.EnableAllBases()
reader.SetLoadBndPatch(1)
reader.Update()
for path, grid in leaves(reader.GetOutput(), []):
    if path[-1] == "Internal":
        print("volume %d nodes %s" % (grid.GetNumberOfPoints(), cells_by_kind(grid)))
    elif len(path) >= 2 and path[-2] == "Patches":
        print("patch %s %s" % (path[-1], cells_by_kind(grid)))
    else:
        print("other %s %s" % ("/".join(path), cells_by_kind(grid)))
