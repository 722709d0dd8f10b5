#!/usr/bin/env python3
"""Checks the /mavtrack/status messages of a recorded bag, or counts a bag's messages.

  check_status.py OUT.bag [level=N] [message~TEXT] [KEY=VALUE ...]   the last status must match
  check_status.py --when KEY=VALUE OUT.bag CONDITIONS...             every status with KEY=VALUE
                                                                     must match (and one exists)
  check_status.py --count BAG TOPIC                                  prints the messages on TOPIC
"""
import sys

import rosbag


def main():
    if sys.argv[1] == "--count":
        with rosbag.Bag(sys.argv[2]) as b:
            print(b.get_message_count(topic_filters=[sys.argv[3]]))
        return 0
    args = sys.argv[1:]
    when = None
    if args[0] == "--when":
        when = args[1].split("=", 1)
        args = args[2:]
    statuses = []
    with rosbag.Bag(args[0]) as b:
        for _, msg, _ in b.read_messages(topics=["/mavtrack/status"]):
            statuses.append(msg.status[0])
    if when:
        statuses = [s for s in statuses if {kv.key: kv.value for kv in s.values}.get(when[0]) == when[1]]
    elif statuses:
        statuses = statuses[-1:]
    if not statuses:
        print("no matching /mavtrack/status message recorded")
        return 1
    ok = all(check(s, args[1:]) for s in statuses)
    return 0 if ok else 1


def check(status, conditions):
    last = status
    values = {kv.key: kv.value for kv in last.values}
    print(f"status: level {last.level}, '{last.message}', {values}")
    ok = True
    for cond in conditions:
        if "~" in cond:
            key, text = cond.split("~", 1)
            got = last.message if key == "message" else values.get(key, "")
            good = text in got
        else:
            key, want = cond.split("=", 1)
            got = str(last.level) if key == "level" else values.get(key)
            good = got == want
        if not good:
            print(f"FAILED: {cond} (got {got!r})")
            ok = False
    return ok


if __name__ == "__main__":
    sys.exit(main())
