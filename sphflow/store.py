"""NetCDF files of a run: the data contract, incremental writers and readers.

particles.nc  dims (time, particle): x, y, u, v, rho, p over (time, particle); kind over particle.
series.nc     dim t: dt, kinetic_energy, ... and the scene's observables, one sample per stride.
error.txt     a job that did not complete: its status and message (two lines), for sweeps.
The NetCDF files carry CF-style ``units`` and ``long_name`` on every variable and the run's
provenance and timings as global attributes. Writers append and sync as the run goes, so a
killed run leaves readable files up to its last flush.

A write that fails half-way can leave an HDF5 file unreadable, so a writer first checks that
the write fits (free disk space and the process's file-size limit, with a reserve for the final
attributes) and refuses it with ``OutputFull`` if not: a full disk stops the run with every file
readable up to the last snapshot that fitted.
"""

import errno
import os
import resource
import shutil
import time
from pathlib import Path

import netCDF4
import numpy as np

PARTICLE_VARS = {
    "x": ("m", "horizontal position"),
    "y": ("m", "vertical position (calm water surface or tank bottom as the scene says)"),
    "u": ("m s-1", "horizontal velocity"),
    "v": ("m s-1", "vertical velocity"),
    "rho": ("kg m-3", "density"),
    "p": ("Pa", "pressure"),
}

SERIES_VARS = {
    "dt": ("s", "time step"),
    "kinetic_energy": ("J m-1", "kinetic energy of the fluid per metre of depth"),
    "potential_energy": ("J m-1", "potential energy of the fluid per metre of depth, from y = 0"),
    "internal_energy": ("J m-1", "elastic energy of the fluid under the Tait law, per metre"),
    "mass": ("kg m-1", "mass of the fluid per metre of depth"),
    "rho_min": ("kg m-3", "smallest fluid density"),
    "rho_max": ("kg m-3", "largest fluid density"),
    "max_speed": ("m s-1", "largest fluid speed"),
    "p_max": ("Pa", "largest fluid pressure"),
}

STATUSES = ("running", "completed", "unstable", "interrupted", "failed")
PARTICLES_FILE, SERIES_FILE, ERROR_FILE = "particles.nc", "series.nc", "error.txt"
RESERVE = 1 << 20  # bytes kept free for the final attributes and the close


class OutputFull(OSError):
    """The next write would not fit on the disk (or under the file-size limit)."""

    def __init__(self, path, room, need, why):
        super().__init__(errno.ENOSPC, f"no room for the next write of {Path(path).name}: "
                         f"{room / 1e6:.2f} MB left, {need / 1e6:.2f} MB needed ({why})")


def room(path):
    """(bytes that can still be written to the file ``path``, what limits it): the free disk
    space, or the room left under RLIMIT_FSIZE (``ulimit -f``) where that is smaller."""
    path = Path(path)
    free, why = shutil.disk_usage(path.parent).free, "disk full"
    limit = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
    if limit != resource.RLIM_INFINITY:
        left = limit - (path.stat().st_size if path.exists() else 0)
        if left < free:
            free, why = left, "file-size limit, ulimit -f"
    return free, why


def _ensure_room(path, nbytes):
    """Raise OutputFull unless ``nbytes`` (twice over, for HDF5's chunk and metadata
    overhead) plus the reserve fit."""
    need = 2 * nbytes + RESERVE
    left, why = room(path)
    if left < need:
        raise OutputFull(path, left, need, why)


def _nc_call(path, call, *args):
    """Run a netCDF4 call; its HDF errors (RuntimeError) become one-line OSErrors."""
    try:
        return call(*args)
    except RuntimeError as err:
        raise OSError(errno.EIO, f"writing {Path(path).name} failed ({err})") from None


def _clean_attrs(attrs):
    out = {}
    for k, v in attrs.items():
        if v is None:
            continue
        if isinstance(v, bool):
            v = int(v)
        elif isinstance(v, (np.floating, np.integer)):
            v = v.item()
        out[k] = v
    return out


def keep_records(path, dim, count):
    """Keep only the first ``count`` records of the unlimited dimension ``dim`` of a NetCDF
    file (a resumed run drops what came after its checkpoint): the file is copied through a
    temporary file and renamed when it holds more. Raises OSError if it holds fewer."""
    path = Path(path)
    with netCDF4.Dataset(path) as src:
        held = len(src.dimensions[dim])
        if held < count:
            raise OSError(errno.EIO, f"{path.name} holds {held} records of {dim}, the checkpoint "
                                     f"counted {count}")
        if held == count:
            return
        tmp = path.with_name(path.name + ".tmp")
        with netCDF4.Dataset(tmp, "w", format="NETCDF4") as dst:
            for name, d in src.dimensions.items():
                dst.createDimension(name, None if d.isunlimited() else len(d))
            for name, var in src.variables.items():
                chunks = var.chunking()
                new = dst.createVariable(name, var.dtype, var.dimensions,
                                         chunksizes=None if chunks == "contiguous" else chunks)
                new.setncatts({k: var.getncattr(k) for k in var.ncattrs()})
                new[:] = var[:count] if var.dimensions and var.dimensions[0] == dim else var[:]
            dst.setncatts({k: src.getncattr(k) for k in src.ncattrs()})
    os.replace(tmp, path)


PRECISIONS = {"double": "f8", "single": "f4"}


class ParticleWriter:
    """Appends particle snapshots to ``particles.nc``, one record of the unlimited ``time``;
    with ``append``, continues an existing file (cut to its first ``append`` records). The
    fields are stored in ``precision`` (``double`` or ``single``: half the bytes, 7 significant
    digits) and, with ``compression`` 1-9, through netCDF4's zlib at that level with the byte
    shuffle (0: none). The time coordinate stays double."""

    def __init__(self, path, kind, attrs, append=None, precision="double", compression=0):
        self.path = Path(path)
        self.bytes = np.dtype(PRECISIONS[precision]).itemsize
        if append is not None:
            keep_records(self.path, "time", append)
            self.ds = netCDF4.Dataset(self.path, "a")
            self.set_attrs(attrs)
            self._no_chunk_cache()
            self.count = append
            self.last_time = float(self.ds["time"][append - 1]) if append else None
            return
        self.ds = netCDF4.Dataset(self.path, "w", format="NETCDF4")
        self.ds.createDimension("time", None)
        self.ds.createDimension("particle", kind.size)
        tv = self.ds.createVariable("time", "f8", ("time",))
        tv.units = "s"
        tv.long_name = "physical time"
        tv.standard_name = "time"
        pv = self.ds.createVariable("particle", "i8", ("particle",))
        pv.long_name = "particle index (fixed for the run)"
        pv[:] = np.arange(kind.size)
        kv = self.ds.createVariable("kind", "i1", ("particle",))
        kv.long_name = "particle kind"
        kv.units = "1"
        kv.flag_values = np.array([0, 1, 2], dtype=np.int8)
        kv.flag_meanings = "fluid wall body"
        kv[:] = kind
        for name, (units, long_name) in PARTICLE_VARS.items():
            var = self.ds.createVariable(name, PRECISIONS[precision], ("time", "particle"),
                                         chunksizes=(1, kind.size), zlib=compression > 0,
                                         complevel=max(compression, 1), shuffle=compression > 0)
            var.units = units
            var.long_name = long_name
        self.set_attrs(attrs)
        self.ds.sync()
        self._no_chunk_cache()  # once the variables exist in the file: before, it is not kept
        self.count = 0
        self.last_time = None

    def _no_chunk_cache(self):
        """Each snapshot writes whole chunks (one per field), which HDF5's chunk cache would
        keep, up to 64 MB a field, until the file closes: 55 MB more per snapshot of a million
        particles, for nothing, since a chunk is never written twice. The fields bypass it."""
        for name in PARTICLE_VARS:
            self.ds[name].set_var_chunk_cache(size=0)

    def write(self, t, snap):
        _ensure_room(self.path, (self.bytes * len(PARTICLE_VARS) + 8) *
                     self.ds.dimensions["particle"].size)
        k = self.count
        self.ds["time"][k] = t
        for name in PARTICLE_VARS:
            self.ds[name][k, :] = snap[name]
        _nc_call(self.path, self.ds.sync)
        self.count += 1
        self.last_time = t

    def set_attrs(self, attrs):
        self.ds.setncatts(_clean_attrs(attrs))

    def close(self):
        if self.ds.isopen():
            _nc_call(self.path, self.ds.close)


class FlushPolicy:
    """When a buffering writer writes what it holds: at ``every`` records, or once
    ``seconds`` of wall time have passed since it last did (``SeriesWriter``,
    ``SurfaceWriter``)."""

    def __init__(self, every, seconds):
        self.every = every
        self.seconds = seconds
        self.last = time.perf_counter()

    def due(self, held):
        return held >= self.every or time.perf_counter() - self.last > self.seconds

    def flushed(self):
        self.last = time.perf_counter()


class SeriesWriter:
    """Buffers per-step samples and appends them to ``series.nc`` every ``flush_every`` samples
    or ``flush_seconds`` of wall time. ``variables``: name -> (units, long_name) over ``t``, or
    (units, long_name, dim) over (t, dim) for a dimension of ``coords`` (dim -> the names along
    it, stored as a string coordinate, e.g. the gauges); the contract's ``SERIES_VARS`` are
    always among them. With ``append``, continues an existing file (cut to its first ``append``
    rows)."""

    def __init__(self, path, variables, attrs, flush_every=1000, flush_seconds=5.0,
                 append=None, coords=None):
        self.path = Path(path)
        self.vars = {**SERIES_VARS, **variables}
        self.coords = dict(coords or {})
        self.blank = {name: np.full(len(self.coords[meta[2]]), np.nan) if len(meta) > 2
                      else np.nan for name, meta in self.vars.items()}
        self.buffer = {name: [] for name in ("t", "step", *self.vars)}
        self.policy = FlushPolicy(flush_every, flush_seconds)
        if append is not None:
            keep_records(self.path, "t", append)
            self.ds = netCDF4.Dataset(self.path, "a")
            self.set_attrs(attrs)
            self.written = append
            return
        self.ds = netCDF4.Dataset(self.path, "w", format="NETCDF4")
        self.ds.createDimension("t", None)
        tv = self.ds.createVariable("t", "f8", ("t",))
        tv.units = "s"
        tv.long_name = "physical time"
        tv.standard_name = "time"
        sv = self.ds.createVariable("step", "i8", ("t",))
        sv.long_name = "time-step number"
        sv.units = "1"
        for dim, names in self.coords.items():
            self.ds.createDimension(dim, len(names))
            cv = self.ds.createVariable(dim, str, (dim,))
            cv.long_name = f"{dim} name"
            for k, name in enumerate(names):
                cv[k] = name
        for name, (units, long_name, *dim) in self.vars.items():
            if dim:
                n = len(self.coords[dim[0]])
                var = self.ds.createVariable(name, "f8", ("t", dim[0]),
                                             chunksizes=(max(1, 4096 // max(n, 1)), n))
            else:
                var = self.ds.createVariable(name, "f8", ("t",), chunksizes=(4096,))
            var.units = units
            var.long_name = long_name
        self.set_attrs(attrs)
        self.ds.sync()
        self.written = 0

    def append(self, sample):
        for name, values in self.buffer.items():
            values.append(sample.get(name, self.blank.get(name, np.nan)))
        if self.policy.due(len(self.buffer["t"])):
            self.flush()

    def flush(self):
        n = len(self.buffer["t"])
        if n:
            _ensure_room(self.path, 8 * n * sum(np.size(v[0]) for v in self.buffer.values()))
            sl = slice(self.written, self.written + n)
            for name, values in self.buffer.items():
                self.ds[name][sl] = np.asarray(values)
                values.clear()
            self.written += n
        _nc_call(self.path, self.ds.sync)
        self.policy.flushed()

    def columns(self):
        """All samples so far (written and buffered) as numpy arrays."""
        self.flush()
        return {name: np.asarray(self.ds[name][:]) for name in ("t", "step", *self.vars)}

    def set_attrs(self, attrs):
        self.ds.setncatts(_clean_attrs(attrs))

    def close(self):
        if self.ds.isopen():
            try:
                self.flush()
            finally:
                _nc_call(self.path, self.ds.close)


SURFACE_FILE = "surface.nc"


class SurfaceWriter:
    """Appends records of the pressure along a body's surface to ``surface.nc``: dims
    ``time`` (unlimited) and ``station``; ``s`` (m from the keel along the side) and ``side``
    (-1 left, +1 right) over station; ``p`` (Pa), ``x``, ``y`` (m) and ``z`` (m above the calm
    surface) over (time, station). With ``append``, continues the file (cut to ``append``).
    Records are buffered and written ``flush_every`` records or ``flush_seconds`` of wall time
    at a time (one slab and one sync, not one per record: a sync costs about a millisecond),
    and by ``flush``, ``columns`` and ``close``."""

    VARS = {"p": ("Pa", "fluid pressure at the station"),
            "x": ("m", "horizontal position of the station"),
            "y": ("m", "vertical position of the station"),
            "z": ("m", "height of the station above the calm water surface")}

    def __init__(self, path, s, side, attrs, append=None, flush_every=200, flush_seconds=5.0):
        self.path = Path(path)
        self.policy = FlushPolicy(flush_every, flush_seconds)
        self.buffer = []  # (t, values) not yet in the file
        if append is not None:
            keep_records(self.path, "time", append)
            self.ds = netCDF4.Dataset(self.path, "a")
            self.count = append
            self.set_attrs(attrs)
            return
        self.ds = netCDF4.Dataset(self.path, "w", format="NETCDF4")
        self.ds.createDimension("time", None)
        self.ds.createDimension("station", s.size)
        tv = self.ds.createVariable("time", "f8", ("time",))
        tv.units, tv.long_name, tv.standard_name = "s", "physical time", "time"
        sv = self.ds.createVariable("s", "f8", ("station",))
        sv.units, sv.long_name = "m", "distance from the keel along the side"
        sv[:] = s
        dv = self.ds.createVariable("side", "i1", ("station",))
        dv.units, dv.long_name = "1", "side of the body: -1 left, +1 right"
        dv[:] = side
        for name, (units, long_name) in self.VARS.items():
            var = self.ds.createVariable(name, "f8", ("time", "station"),
                                         chunksizes=(1, s.size))
            var.units, var.long_name = units, long_name
        self.set_attrs(attrs)
        self.ds.sync()
        self.count = 0

    def columns(self):
        """Every record so far: time, s, side and the (time, station) variables, as arrays."""
        self.flush()
        return {name: np.asarray(self.ds[name][:]) for name in ("time", "s", "side", *self.VARS)}

    def write(self, t, values):
        """Add one record (copies of ``values``' arrays)."""
        self.buffer.append((t, {name: np.array(values[name], dtype=float)
                                for name in self.VARS}))
        if self.policy.due(len(self.buffer)):
            self.flush()

    def flush(self):
        """Write the buffered records and sync the file."""
        n = len(self.buffer)
        if n:
            stations = self.ds.dimensions["station"].size
            _ensure_room(self.path, 8 * (len(self.VARS) + 1) * stations * n)
            rows = slice(self.count, self.count + n)
            self.ds["time"][rows] = np.array([t for t, _ in self.buffer])
            for name in self.VARS:
                self.ds[name][rows, :] = np.stack([v[name] for _, v in self.buffer])
            self.count += n
            self.buffer.clear()
        _nc_call(self.path, self.ds.sync)
        self.policy.flushed()

    def set_attrs(self, attrs):
        self.ds.setncatts(_clean_attrs(attrs))

    def close(self):
        if self.ds.isopen():
            try:
                self.flush()
            finally:
                _nc_call(self.path, self.ds.close)


def _xarray():
    """xarray, imported when a file is read (a run writes with netCDF4 alone, and xarray with
    pandas takes most of a second to import)."""
    import xarray

    return xarray


def open_surface(run_dir, chunks=None):
    """``surface.nc`` of a run directory (a scene with a body) as an xarray Dataset."""
    return _xarray().open_dataset(Path(run_dir) / SURFACE_FILE, chunks=chunks)


def write_error(run_dir, status, message):
    """``error.txt`` of a job that did not complete (read back by ``read_error``)."""
    (Path(run_dir) / ERROR_FILE).write_text(f"status: {status}\nerror: {message}\n")


def read_error(run_dir):
    """(status, message) from a run directory's ``error.txt``, or None if it has none."""
    path = Path(run_dir) / ERROR_FILE
    if not path.is_file():
        return None
    lines = dict(line.split(": ", 1) for line in path.read_text().splitlines() if ": " in line)
    return lines.get("status"), lines.get("error")


def open_particles(run_dir, chunks=None):
    """``particles.nc`` of a run directory as an xarray Dataset (``chunks`` as for
    ``xarray.open_dataset``; {} gives lazy dask arrays where dask is installed)."""
    return _xarray().open_dataset(Path(run_dir) / PARTICLES_FILE, chunks=chunks)


def open_series(run_dir, chunks=None):
    """``series.nc`` of a run directory as an xarray Dataset."""
    return _xarray().open_dataset(Path(run_dir) / SERIES_FILE, chunks=chunks)
