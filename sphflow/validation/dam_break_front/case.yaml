# Koshizuka & Oka's (1996) dam break: the surge front's position to T = t sqrt(2g/L) = 2.5.
title: dam break, surge front
reference: Koshizuka & Oka (1996), front position
data: dambreak_koshizuka_oka_1996_front.csv
figure: front
runs:
  quick: [[scene=dam_break, size=tiny]]
  full: [[scene=dam_break, size=small]]
scores:
  error_front_rms:
    what: RMS relative error of the front's position at the data's times
    tolerance: {quick: 0.1, full: 0.1}
