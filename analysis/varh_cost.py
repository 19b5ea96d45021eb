"""What a smoothing length per particle costs the gather pair loop at one level: the uniform
loop against its ``varh`` form with every particle at the run's h (bitwise the same rates),
timed alternately in one process on a scene's stepper after its warm-up steps.

    python analysis/varh_cost.py --scene dam_break --size medium --threads 1 --calls 20

Prints the fastest and the median call of each, in ms, and their ratio.
"""

import argparse
import statistics
import time


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default="dam_break")
    ap.add_argument("--size", default="medium")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--calls", type=int, default=20)
    a = ap.parse_args(argv)
    import numba
    import numpy as np

    from sphflow.bench import Case
    from sphflow.core import rates
    from sphflow.core.step import RATE_LITERALS, specialise

    numba.set_num_threads(a.threads)
    st = Case(a.scene, a.size, "gather", 5).stepper
    uniform_args = st._rate_args(own_h=(False, np.zeros(1)))
    varh_args = st._rate_args(own_h=(True, np.full(st.n, st.params.h)))
    loops = {name: (specialise(rates.fluid_rates, args, RATE_LITERALS), args)
             for name, args in (("uniform", uniform_args), ("varh", varh_args))}
    times = {name: [] for name in loops}
    for _ in range(a.calls):
        for name, (loop, args) in loops.items():
            t0 = time.perf_counter()
            loop(*args)
            times[name].append(1e3 * (time.perf_counter() - t0))
    for name, ts in times.items():
        print(f"{name}: fastest {min(ts):.2f} ms, median {statistics.median(ts):.2f} ms")
    print(f"varh / uniform: fastest {min(times['varh']) / min(times['uniform']):.3f}, "
          f"median {statistics.median(times['varh']) / statistics.median(times['uniform']):.3f}"
          f" ({st.n} particles, {a.threads} thread(s))")


if __name__ == "__main__":
    main()
