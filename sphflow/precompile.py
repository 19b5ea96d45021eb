"""Compile the kernels a run needs and Numba's cache lacks on several cores at once.

Numba compiles one function at a time: with an empty cache the default wedge compiles for
about 20 s on one core of a two-core machine (``analysis/compile_times.py``). Before a run
compiles anything, ``compile_missing_kernels`` rehearses the stepper's calls on the dummy tank
of ``run.compile_core`` (``core.rehearsal``: nothing is compiled, and the kernels the cache
lacks are found with their exact signatures). If any are missing, it rehearses the whole run on
a tiny copy of itself (its config at ``size=tiny``: the same kernels with the same types, with
its callbacks' warm-up and its first step), which finds the rest, and then has the missing
kernels compiled into the cache by several processes at once, this one among them, from one
list, the largest first, each process taking the next kernel when it is free. The run then
loads them all from the cache: the compiled code, and so every result, is what a serial
compilation gives. A run whose kernels are cached pays one look at the cache's index per
kernel.

The processes: ``SPHFLOW_COMPILE_PROCESSES`` (1: compile serially, as Numba does), else the
cores this process may use, at most 8. Anything that stops the rehearsal or a helper only
leaves its kernels to the serial compilation that follows.
"""

import collections
import importlib
import logging
import os
import pickle
import subprocess
import sys
import tempfile
import threading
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
    done = compile_on_processes(missing, helpers)
    log.debug("kernels compiled by each process: %s", done)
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


def heaviest_first(missing):
    """The (dispatcher, signature) pairs ``missing`` in the order they are handed out: the
    heaviest ``weight`` first, so that the light ones fill the processes' ends."""
    return sorted(missing, key=lambda item: -weight(item[0]))


def _start_helper():
    """A helper process (``python -m sphflow.precompile``) that imports the core, then compiles
    the kernels it is sent on its standard input, one at a time, answering each on its
    standard output; what it says otherwise goes to a temporary file."""
    env = dict(os.environ)  # the helpers import this sphflow, wherever it was imported from
    root = str(Path(__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join([root, *filter(None, [env.get("PYTHONPATH")])])
    said = tempfile.TemporaryFile()
    helper = subprocess.Popen([sys.executable, "-m", "sphflow.precompile"], env=env,
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=said)
    helper.said = said
    return helper


def compile_on_processes(missing, helpers):
    """Compile the (dispatcher, signature) pairs ``missing`` into Numba's cache, here and in
    the ``helpers`` (from ``_start_helper``) at the same time, from one list in
    ``heaviest_first`` order: whichever process is free takes the next kernel (list
    scheduling: no guess of how long each kernel takes has to be right). A thread here feeds
    each helper; a helper that fails leaves its kernel to the run, which compiles it when it
    needs it. Returns how many kernels each process compiled, this one first."""
    # pickled here, before the feeders start: they touch no Numba object
    queue = collections.deque((d, sig, pickle.dumps((d.py_func.__module__,
                                                     d.py_func.__qualname__, sig)))
                              for d, sig in heaviest_first(missing))
    lock = threading.Lock()
    done = [0] * (len(helpers) + 1)

    def take():
        with lock:
            return queue.popleft() if queue else None

    def feed(k, helper):
        try:
            while (item := take()) is not None:
                helper.stdin.write(item[2])
                helper.stdin.flush()
                if helper.stdout.readline() != b"compiled\n":
                    break  # it failed: that kernel compiles in the run, when needed
                done[k] += 1
        except OSError:  # it died: the same
            pass
        finally:
            try:
                helper.stdin.close()
            except OSError:
                pass

    feeders = [threading.Thread(target=feed, args=(k + 1, h), daemon=True)
               for k, h in enumerate(helpers)]
    for feeder in feeders:
        feeder.start()
    while (item := take()) is not None:
        item[0].compile(item[1])
        done[0] += 1
    for feeder in feeders:
        feeder.join()
    for helper in helpers:
        if helper.wait() != 0:
            helper.said.seek(0)
            err = helper.said.read().decode(errors="replace")
            log.debug("a compile helper failed: %s", err.strip()[-500:])
        helper.stdout.close()
        helper.said.close()
    return done


def _helper():
    """Compile the kernels pickled one at a time on standard input, each (module, qualified
    name, signature), answering ``compiled`` for each on what was standard output (anything
    else printed goes to standard error)."""
    answer = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)
    import sphflow.core.step  # noqa: F401 - numba and the core, before the first kernel

    while True:
        try:
            module, qualname, sig = pickle.load(sys.stdin.buffer)
        except EOFError:
            return
        kernel = importlib.import_module(module)
        for part in qualname.split("."):
            kernel = getattr(kernel, part)
        kernel.compile(sig)
        answer.write(b"compiled\n")
        answer.flush()


if __name__ == "__main__":
    _helper()
