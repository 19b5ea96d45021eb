"""Compile the kernels a run needs and Numba's cache lacks on several cores at once.

Numba compiles one function at a time: with an empty cache the default wedge compiles for
about 20 s on one core of a two-core machine (``analysis/compile_times.py``). Before a run
compiles anything, ``compile_missing_kernels`` rehearses the stepper's calls on the dummy tank
of ``run.compile_core`` (``core.rehearsal``: nothing is compiled, and the kernels the cache
lacks are found with their exact signatures). If any are missing, it rehearses the whole run
on a tiny copy of itself (its config at ``size=tiny``: the same kernels with the same types,
with its callbacks' warm-up and its first step), which finds the rest, and then has the
missing kernels compiled into the cache by several processes at once, this one among them,
the largest first. The run then loads them all from the cache: the compiled code, and so every
result, is what a serial compilation gives. A run whose kernels are cached pays one look at
the cache's index per kernel.

The processes: ``SPHFLOW_COMPILE_PROCESSES`` (1: compile serially, as Numba does), else the
cores this process may use, at most 8. Anything that stops the rehearsal or a helper only
leaves its kernels to the serial compilation that follows.
"""

import importlib
import logging
import os
import pickle
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

log = logging.getLogger("sphflow")

ENV = "SPHFLOW_COMPILE_PROCESSES"
MOST = 8


def processes():
    """How many processes compile at once (see the module's docstring)."""
    from .config import ConfigError, available_cores

    value = os.environ.get(ENV, "").strip()
    if not value:
        return min(available_cores(), MOST)
    try:
        n = int(value)
    except ValueError:
        n = 0
    if n < 1:
        raise ConfigError(ENV, value, "a whole number >= 1 (1: compile serially)")
    return n


def compile_missing_kernels(spec, params, with_body, band_sort):
    """Compile what a run of ``spec`` (its ``params``, a body or not, the sort by bands or not)
    needs and the cache lacks, on ``processes()`` processes; returns how many kernels were
    missing (0 when the cache held them all, or when compiling serially)."""
    n = processes()
    if n < 2:
        return 0
    from .core.rehearsal import rehearsing
    from .run import compile_core

    t0 = time.perf_counter()
    helpers = []
    with _quiet(), rehearsing() as rehearsal:
        try:
            compile_core(params, with_body, band_sort)
            if rehearsal.missing:  # the helpers start (import numba) while the rest rehearses
                helpers = [_start_helper() for _ in range(n - 1)]
                _rehearse_tiny_copy(spec, band_sort)
        except Exception as err:  # noqa: BLE001 - what it found so far still compiles
            log.debug("the compile rehearsal stopped (%s: %s)", type(err).__name__, err)
    missing = rehearsal.missing
    if missing:
        log.info("compiling %d kernels on %d processes (rehearsed in %.2f s)", len(missing),
                 min(n, len(missing)), time.perf_counter() - t0)
    compile_on_processes(missing, helpers)
    return len(missing)


def _rehearse_tiny_copy(spec, band_sort):
    """Rehearse a run of ``spec`` at size tiny, in a temporary folder, to the end of its first
    step: its stepper, its callbacks' warm-up and their calls at t = 0."""
    from omegaconf import OmegaConf

    from .config import validate
    from .preflight import plan as plan_of
    from .run import build, compile_core, provenance, simulation, stepper_over
    from .simulation import Callback

    cfg = OmegaConf.create(spec.config_yaml)
    cfg.size, cfg.t_end, cfg.resume = "tiny", None, None
    cfg.output.dt, cfg.output.surface_dt = None, None
    cfg.output.checkpoint_minutes, cfg.output.progress = 0, "off"
    tiny = validate(cfg)
    plan = plan_of(tiny)
    parts, body = build(plan)
    compile_core(plan.params, body is not None, band_sort)
    stepper = stepper_over(plan, parts, body)

    class FirstStep(Callback):
        def __call__(self, sim):
            if sim.clock.step >= 1:
                sim.stop("completed", "rehearsed")

    with tempfile.TemporaryDirectory() as tmp:
        sim, _ = simulation(tiny, plan, stepper, parts, Path(tmp),
                            provenance(tiny, plan, parts), 0.0)
        sim.callbacks.insert(0, FirstStep())
        sim.run()


class _quiet:
    """No log lines and no warnings from a rehearsal: its run is not the user's."""

    def __enter__(self):
        self.warnings = warnings.catch_warnings()
        self.warnings.__enter__()
        warnings.simplefilter("ignore")
        logging.disable(logging.CRITICAL)

    def __exit__(self, *exc):
        logging.disable(logging.NOTSET)
        self.warnings.__exit__(*exc)


def weight(dispatcher, seen=None):
    """A kernel's compilation cost, guessed from its code: its bytecode and that of the kernels
    it calls (each once), twice over where it is parallel (every prange builds a gufunc)."""
    from numba.core.dispatcher import Dispatcher

    seen = set() if seen is None else seen
    seen.add(dispatcher)
    code = dispatcher.py_func.__code__
    total = len(code.co_code) * (2 if dispatcher.targetoptions.get("parallel") else 1)
    for name in code.co_names:
        callee = dispatcher.py_func.__globals__.get(name)
        if isinstance(callee, Dispatcher) and callee not in seen:
            total += weight(callee, seen)
    return total


def shares(missing, n):
    """The (dispatcher, signature) pairs ``missing`` cut into at most ``n`` lists of about equal
    ``weight``: the heaviest first, each to the lightest list so far."""
    groups = [[] for _ in range(min(n, len(missing)))]
    loads = [0] * len(groups)
    for item in sorted(missing, key=lambda item: -weight(item[0])):
        k = loads.index(min(loads))
        groups[k].append(item)
        loads[k] += weight(item[0])
    return groups


def _start_helper():
    """A helper process (``python -m sphflow.precompile``) that imports the core, then waits
    for the kernels to compile on its standard input."""
    env = dict(os.environ)  # the helpers import this sphflow, wherever it was imported from
    root = str(Path(__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join([root, *filter(None, [env.get("PYTHONPATH")])])
    return subprocess.Popen([sys.executable, "-m", "sphflow.precompile"], env=env,
                            stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)


def compile_on_processes(missing, helpers):
    """Compile the (dispatcher, signature) pairs ``missing`` into Numba's cache: the first
    share here, the others each in one of the ``helpers`` (from ``_start_helper``) at the same
    time; a helper left without a share just ends."""
    groups = shares(missing, len(helpers) + 1) if missing else []
    for k, helper in enumerate(helpers):
        group = groups[k + 1] if k + 1 < len(groups) else []
        try:
            helper.stdin.write(pickle.dumps([(d.py_func.__module__, d.py_func.__qualname__,
                                              sig) for d, sig in group]))
            helper.stdin.close()
        except OSError:  # it died starting: its share compiles here when the run needs it
            pass
    for dispatcher, sig in groups[0] if groups else ():
        dispatcher.compile(sig)
    for helper in helpers:
        err = helper.stderr.read().decode(errors="replace")
        if helper.wait() != 0:  # its kernels compile here, in turn, when the run needs them
            log.debug("a compile helper failed: %s", err.strip()[-500:])


def _helper():
    """Compile the kernels pickled on standard input: (module, qualified name, signature)."""
    import sphflow.core.step  # noqa: F401 - numba and the core, before the list arrives

    for module, qualname, sig in pickle.load(sys.stdin.buffer):
        kernel = importlib.import_module(module)
        for part in qualname.split("."):
            kernel = getattr(kernel, part)
        kernel.compile(sig)


if __name__ == "__main__":
    _helper()
