# Buchner (2002): a column H = 0.6 m high and 2H wide in a tank 5.366 H long; the pressure on the
# downstream wall at probe P1 against shared/reference/dambreak_buchner2002_P1_pressure.csv.
# The probe's height differs between public reproductions, so both are gauges: P1 at 0.2 H
# (PySPH's db_2d_buchner) and P1_low, a sensor 8.4 mm high centred 6 mm above the floor
# (TrixiParticles.jl's validation). T = t sqrt(g / H).
defaults:
  - dam_break
  - _self_

_target_: sphflow.scenes.dam_break.DamBreakBuchner
name: dam_break_buchner
column_width: 1.2        # 2H, m
column_height: 0.6       # H, m
tank_length: 3.2196      # 5.366 H, m
wall_height: 3.0         # 5 H: the run-up on the downstream wall stays in the tank (with free-slip walls it passed 2.5 H at 51,800 particles)
t_end_nondim: 7.0        # in T = t sqrt(g / H): the data run to 7.3
output_dt_nondim: 0.5
gauges:
  - {name: P1, x: 3.2196, y: 0.12}
  - {name: P1_low, x: 3.2196, y: 0.006, size: 0.0084}
