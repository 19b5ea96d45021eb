# Yettou, Desrochers & Champoux (2006) drop test: deadrise 25 deg, measured velocity to 40 ms.
# Experiment: shared/reference/wedge_yettou2006_25deg_velocity.csv (copy in sphflow/data).
name: wedge_yettou
deadrise: 25.0      # degrees
breadth: 1.2        # chine to chine, m
mass: 94.0          # kg per metre of depth
v0: 5.05            # downward speed at first contact, m/s
drop_height: 0.0    # keel above the calm surface at t = 0 (0: touching), m
tank_width: 2.5     # m
water_depth: 1.1    # m
dof: heave          # heave (vertical only, the paper's) | planar (surge, heave, pitch)
heel: 0.0           # initial heel angle, degrees (planar)
motion: free        # free | forced (driven down at v0)
reference: yettou2006  # score against the experiment
t_end: 0.04         # s
output_dt: 0.01     # s: snapshots at 0, 10, 20, 30 (the paper's Fig. 4) and 40 ms
gravity: true
