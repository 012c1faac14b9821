#!/usr/bin/env python3
"""check_coupled_xdmf.py DIR [INSTANT...]

A coupled run's <instant>_coupled.xdmf shows the finite-element mesh and the particles of one
instant together. Checked for each instant: the file is XDMF with one spatial collection of two
grids, a hexahedral mesh and a point cloud; every HDF5 data item names a dataset that exists, with
as many values as the item's dimensions say; the point cloud holds every particle of the state
file, and the mesh's time is the particles' time.
"""
import sys
import xml.etree.ElementTree as ET
from math import prod
from pathlib import Path

import h5py


def fail(message):
    print("FAIL:", message)
    sys.exit(1)


def check(directory: Path, instant: str):
    path = directory / f"{instant}_coupled.xdmf"
    if not path.is_file():
        fail(f"{path} missing")
    root = ET.parse(path).getroot()
    collections = root.findall("./Domain/Grid")
    if len(collections) != 1 or collections[0].get("CollectionType") != "Spatial":
        fail(f"{path}: not one spatial collection")
    grids = collections[0].findall("./Grid")
    topologies = sorted(g.find("Topology").get("TopologyType") for g in grids)
    if topologies != ["Hexahedron", "Polyvertex"]:
        fail(f"{path}: grids {topologies}, expected a mesh and a point cloud")
    for item in root.iter("DataItem"):
        if item.get("Format") != "HDF":
            continue
        file_name, dataset = item.text.strip().split(":")
        with h5py.File(directory / file_name, "r") as h5:
            if dataset not in h5:
                fail(f"{path}: {file_name}:{dataset} does not exist")
            expected = prod(int(d) for d in item.get("Dimensions").split())
            if h5[dataset].size != expected:
                fail(f"{path}: {file_name}:{dataset} holds {h5[dataset].size} values, "
                     f"the item says {expected}")
    cloud = next(g for g in grids if g.find("Topology").get("TopologyType") == "Polyvertex")
    mesh = next(g for g in grids if g.find("Topology").get("TopologyType") == "Hexahedron")
    state = cloud.find("./Geometry/DataItem").text.strip().split(":")[0]
    with h5py.File(directory / state, "r") as h5:
        n, time = int(h5.attrs["n_particles"]), float(h5.attrs["time"])
    if int(cloud.find("Topology").get("NumberOfElements")) != n:
        fail(f"{path}: the point cloud has not the {n} particles of {state}")
    mesh_time = float(mesh.find("Time").get("Value"))
    if abs(mesh_time - time) > 1e-9 * max(1.0, abs(time)):
        fail(f"{path}: mesh at t = {mesh_time}, particles at t = {time}")
    print(f"{path.name}: mesh and {n} particles at t = {time:g}")


def main():
    directory = Path(sys.argv[1])
    instants = sys.argv[2:] or sorted(p.name[: -len("_coupled.xdmf")]
                                      for p in directory.glob("*_coupled.xdmf"))
    if not instants:
        fail(f"no *_coupled.xdmf in {directory}")
    for instant in instants:
        check(directory, instant)


if __name__ == "__main__":
    main()
