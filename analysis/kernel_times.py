"""Microseconds per call of the pair loop and of the wall pressure on one and two threads, on
the default wedge's stepper after 20 steps: the fastest of 7 repeats of 100 calls each.

    python analysis/kernel_times.py [scene] [size]

Run it in each of two trees in turn (a tree's ``sphflow`` is imported from the working
directory) and compare the fastest rounds: one kernel's time, apart from the rest of a step.
"""

import sys
import time

import numba


def best_us(fn, calls=100, repeats=7):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - t0) / calls)
    return 1e6 * best


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    scene, size = (argv + ["wedge", "small"][len(argv):])[:2]
    sys.path.insert(0, ".")
    from tests.helpers import stepper_for

    st = stepper_for(f"scene={scene}", f"size={size}")
    st.prepare()
    for _ in range(20):
        st.step(st.next_dt())
    out = {}
    for threads in (1, min(2, numba.config.NUMBA_NUM_THREADS)):
        numba.set_num_threads(threads)
        out[f"pair_loop_us_{threads}"] = best_us(
            lambda: st._fluid_rates(*(st._rate_args() + st._rate_extra)))
        out[f"wall_pressure_us_{threads}"] = best_us(lambda: st._wall_pressure(*st._wall_args()))
    print({k: round(v, 1) for k, v in out.items()})


if __name__ == "__main__":
    main()
