#!/usr/bin/env python3
"""Checks a recorded mavtrack_node track (/mavtrack/pose) against a simulated bag's /ground_truth.

Both are matched by their header stamps (sensor time): the ground truth is interpolated linearly
at each estimate's stamp. Fails unless the track covers most of the flight and its RMSE is small.
Usage: check_track.py OUT.bag SIM.bag
"""
import bisect
import math
import sys

import rosbag


def stamped(bag, topic):
    out = []
    with rosbag.Bag(bag) as b:
        for _, msg, _ in b.read_messages(topics=[topic]):
            p = msg.pose.position
            out.append((msg.header.stamp.to_sec(), p.x, p.y, p.z))
    return out


def status(bag):
    last = None
    with rosbag.Bag(bag) as b:
        for _, msg, _ in b.read_messages(topics=["/mavtrack/status"]):
            last = {kv.key: kv.value for kv in msg.status[0].values}
    return last


def main():
    out_bag, sim_bag = sys.argv[1:3]
    est, gt = stamped(out_bag, "/mavtrack/pose"), stamped(sim_bag, "/ground_truth")
    st = status(out_bag)
    gt_t = [g[0] for g in gt]
    errors = []
    for t, x, y, z in est:
        i = bisect.bisect_left(gt_t, t)
        if i == 0 or i >= len(gt):
            continue
        a, b = gt[i - 1], gt[i]
        w = (t - a[0]) / (b[0] - a[0])
        gx, gy, gz = (a[k] + w * (b[k] - a[k]) for k in (1, 2, 3))
        errors.append(math.dist((x, y, z), (gx, gy, gz)))
    span = est[-1][0] - est[0][0] if est else 0.0
    rmse = math.sqrt(sum(e * e for e in errors) / len(errors)) if errors else float("inf")
    print(f"{len(est)} poses over {span:.2f} s of sensor time, RMSE {rmse:.4f} m, max {max(errors, default=0):.4f} m")
    print(f"node status: {st}")
    ok = len(errors) >= 100 and span >= 3.0 and rmse < 0.05
    if st is None:
        print("no /mavtrack/status message recorded")
        ok = False
    if not ok:
        print("FAILED: expected >= 100 poses over >= 3 s with RMSE < 0.05 m")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
