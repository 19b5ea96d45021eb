# Water at rest in an open tank; pressure against rho0 g (H - y).
_target_: sphflow.scenes.hydrostatic.Hydrostatic
name: hydrostatic
width: 1.0       # tank width, m
depth: 0.5       # water depth H, m
t_end: 1.0       # default end time, s
output_dt: 0.1   # default snapshot interval, s
gravity: true
gauges: []      # pressure gauges on the walls: {name, x, y[, size]} (series.nc: gauge_p)
