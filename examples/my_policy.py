#!/usr/bin/env python3
"""A search policy written in Python, benchmarked against DAR on Table I's scenes.

    PYTHONPATH=build/python /usr/bin/python3 examples/my_policy.py [scenes per count] [result.json]

The policy pushes the candidate that moves its object farthest, trying each (object, side)
once before it repeats any. laxray.bench runs it beside DAR on the same scenes, with the same
statistics and result JSON as `laxray bench`.
"""
import sys

import laxray


class LongestPush:
    name = "longest_push"

    def decide(self, observation, memory):
        # memory: a dict, fresh for each rollout
        pushes = laxray.candidate_pushes(observation)
        tried = memory.setdefault("tried", set())
        fresh = [p for p in pushes if (p.label, p.side) not in tried] or pushes
        if not fresh:
            return None
        best = max(fresh, key=lambda p: abs(p.distance))
        tried.add((best.label, best.side))
        return best


def main():
    # the scene count as given, else the protocol's default (None: laxray.bench's own)
    scenes = int(sys.argv[1]) if len(sys.argv) > 1 else None
    out = sys.argv[2] if len(sys.argv) > 2 else None
    result = laxray.bench(policies=["dar", LongestPush()], scenes=scenes, threads=2, out=out)
    for row in result["average"]:
        steps = row["steps_mean"]
        print(f"{row['policy']:>14}: success {row['success_rate']:.2f}, steps "
              + (f"{steps:.2f}" if steps is not None else "-"))


if __name__ == "__main__":
    main()
