# Water column of width L and height 2L collapsing in a tank 4L wide (Koshizuka & Oka 1996).
_target_: sphflow.scenes.dam_break.DamBreak
name: dam_break
column_width: 0.146      # L, m (Koshizuka & Oka's column)
column_height: 0.292     # 2L, m
tank_length: 0.584       # 4L, m
wall_height: 0.3212      # 2.2 L, m
t_end_nondim: 2.5        # default end time as T = t sqrt(2 g / L)
output_dt_nondim: 0.25   # default snapshot interval in T
gravity: true
gauges: []      # pressure gauges on the walls: {name, x, y[, size]} (series.nc: gauge_p)
