"""Export a run's particle snapshots for ParaView: one VTU file per snapshot (written by meshio)
and a ParaView collection (``particles.pvd``) that orders them in time."""

from pathlib import Path

import numpy as np

from ..store import open_particles


def export_vtk(run_dir, out_dir=None):
    """Write ``<run_dir>/vtk/particles_NNNN.vtu`` and ``particles.pvd``; returns the .pvd path.
    Open the .pvd in ParaView (points: x, y, 0; data: velocity, rho, p, kind)."""
    import meshio

    run_dir = Path(run_dir)
    out = Path(out_dir) if out_dir else run_dir / "vtk"
    out.mkdir(parents=True, exist_ok=True)
    entries = []
    with open_particles(run_dir) as p:
        kind = p.kind.values.astype(np.int32)
        n = kind.size
        cells = [("vertex", np.arange(n).reshape(-1, 1))]
        for k, t in enumerate(p.time.values):
            pts = np.column_stack([p.x.values[k], p.y.values[k], np.zeros(n)])
            vel = np.column_stack([p.u.values[k], p.v.values[k], np.zeros(n)])
            name = f"particles_{k:04d}.vtu"
            meshio.write(out / name, meshio.Mesh(pts, cells, point_data={
                "velocity": vel, "rho": p.rho.values[k], "p": p.p.values[k], "kind": kind}))
            entries.append((float(t), name))
    pvd = out / "particles.pvd"
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1">', "  <Collection>"]
    lines += [f'    <DataSet timestep="{t!r}" group="" part="0" file="{name}"/>'
              for t, name in entries]
    lines += ["  </Collection>", "</VTKFile>", ""]
    pvd.write_text("\n".join(lines))
    return pvd
