# Teach-in (the paper's 4.2) by the paper's own procedure: the recorded dig cycle of
# teach-in-cycle.yaml reduced to every 4th sample and reproduced "via PTP2 procedures", straight
# in time between the kept samples, each corner rounded so that it passes within 1 mm of its
# sample (the motion does not stop there), at rest at both ends. docs/teach_in.md compares it
# with the cubic reproduction at every N.
machine: exact
sample_time: 10 ms
method: teach_in
recording: teach-in-cycle.csv   # t,boom,arm,bucket in s and m, one row per 10 ms sample
space: cylinders
decimate: 4
reproduce: linear
node_tolerance: 1 mm
