# Teach-in (the paper's 4.2, Fig. 5): a recorded dig cycle on the eXact arm, reproduced from
# every 4th sample with the cubic of eq. (1)-(3) in time, and closed back to its first position.
#
# The recording is synthetic (no operator recording exists yet): teach-in-cycle.csv is written
# by dig_cycle_csv() in tests/test_teach_in.cpp, a PTP2 cubic dig cycle through six nodes
# (above the cut, penetrate, drag, fill, lift, curl), timed time_optimal under 70% of the
# machine's limits, plus a slow operator-like wobble of 2-3 mm per cylinder, at 1 um
# resolution. EXMO_WRITE_EXAMPLES=1 build-teach/exmo_tests --gtest_filter='TeachInExample.*'
# rewrites it. docs/teach_in.md has the decimation study on it.
machine: exact
sample_time: 10 ms
method: teach_in
recording: teach-in-cycle.csv   # t,boom,arm,bucket in s and m, one row per 10 ms sample
space: cylinders
decimate: 4
close_cycle: true
