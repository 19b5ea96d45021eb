# Free fall of a rigid symmetric wedge into calm water (the seed paper's case, deadrise 20 deg).
# Geometry, mass and impact speed of Yettou et al. (2006); Shah's 20-deg data are not public.
_target_: sphflow.scenes.wedge.Wedge
name: wedge
deadrise: 20.0      # degrees
breadth: 1.2        # chine to chine, m
mass: 94.0          # kg per metre of depth
v0: 5.05            # downward speed at first contact, m/s
drop_height: 0.0    # keel above the calm surface at t = 0 (0: touching), m
tank_width: 2.5     # m
water_depth: 1.1    # m
dof: heave          # heave (vertical only, the paper's) | planar (surge, heave, pitch)
heel: 0.0           # initial heel angle, degrees (planar)
motion: free        # free | forced (driven down at v0)
reference: null     # yettou2006: score against the 25-degree experiment
t_end: 0.04         # s
output_dt: 0.01     # s: snapshots at 0, 10, 20, 30 (the paper's Fig. 4) and 40 ms
gravity: true
gauges:             # pressure gauges (series.nc: gauge_p), s m up the right side from the keel
  - {name: R10, s: 0.1, side: right}
  - {name: R20, s: 0.2, side: right}
  - {name: R30, s: 0.3, side: right}
  - {name: R40, s: 0.4, side: right}
  - {name: R50, s: 0.5, side: right}
surface_dt: 0.0005  # s between records of surface.nc, the pressure along both sides
