"""The rollout browser in a real headless browser (Debian's chromium), run by CTest.

Makes a small bench result and its report, then loads the page from disk with
`chromium --headless --dump-dom` and checks: no console message or uncaught exception, the
cells table, the scene list (all scenes, then filtered through the URL hash: the count must
equal the one computed here from the result file), and the scene view of a rollout of N steps
shows N steps for every policy. Exits 77 (CTest: skipped) when chromium is not installed.
usage: report_browser_test.py PATH/TO/laxray
"""
import html.parser
import json
import os
import shutil
import subprocess
import sys
import tempfile

from checks import Checks

SKIP = 77


class Counter(html.parser.HTMLParser):
    """Counts elements by (tag, class word) and keeps their attributes."""

    def __init__(self):
        super().__init__()
        self.elements = []

    def handle_starttag(self, tag, attrs):
        self.elements.append((tag, dict(attrs)))

    def count(self, cls, **attrs):
        n = 0
        for _, a in self.elements:
            if cls in (a.get("class") or "").split() and all(a.get(k) == v for k, v in attrs.items()):
                n += 1
        return n

    def by_id(self, ident):
        return [a for _, a in self.elements if a.get("id") == ident]


def load(chromium, page, fragment, tmp):
    """The DOM after the page's scripts ran, and the browser's console lines."""
    profile = tempfile.mkdtemp(dir=tmp)
    url = "file://" + page + ("#" + fragment if fragment else "")
    cmd = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", "--user-data-dir=" + profile, "--virtual-time-budget=5000",
           "--enable-logging=stderr", "--v=0", "--dump-dom", url]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120,
                       env=dict(os.environ, HOME=tmp))
    if p.returncode != 0:
        sys.exit(f"FAIL: chromium exited {p.returncode} on {url}:\n{p.stderr[-2000:]}")
    console = [l for l in p.stderr.splitlines() if "CONSOLE" in l or "Uncaught" in l]
    dom = Counter()
    dom.feed(p.stdout)
    return dom, console


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    laxray = os.path.abspath(sys.argv[1])
    chromium = shutil.which("chromium")
    if chromium is None:
        print("skipped: chromium is not installed (scripts/setup installs it)")
        return SKIP
    check = Checks()

    with tempfile.TemporaryDirectory(prefix="laxray_report_browser_") as tmp:
        result = os.path.join(tmp, "r.json")
        subprocess.run([laxray, "bench", "--policies", "scan,dar,der1", "--occluders", "2,6",
                        "--scenes", "4", "--threads", "2", "-q", "-o", result], check=True)
        out = os.path.join(tmp, "rep")
        subprocess.run([laxray, "report", result, "--out", out, "--threads", "2", "-q"],
                       check=True, stdout=subprocess.DEVNULL)
        page = os.path.join(out, "index.html")
        with open(result) as f:
            rollouts = json.load(f)["rollouts"]
        scenes = {}
        for r in rollouts:
            scenes.setdefault((r["occluders"], r["scene"]), {})[r["policy"]] = r
        policies = ["scan", "dar", "der1"]

        def loaded(fragment):
            dom, console = load(chromium, page, fragment, tmp)
            check(not console, f"#{fragment}: no console messages {console[:3]}")
            return dom

        # the cells table: one link per (policy, occluders) cell
        dom = loaded("")
        check(len(dom.by_id("cells")) == 1, "the cells table is shown by default")
        check(sum(1 for t, a in dom.elements if t == "a" and "view=scenes&policy=" in a.get("href", ""))
              == 6, "6 cells link to their scenes")

        # the scene list, unfiltered and filtered through the hash
        dom = loaded("view=scenes")
        check(dom.count("scene-row") == len(scenes), f"{len(scenes)} scenes listed unfiltered")
        filters = [("a=dar&b=der1", lambda s: s["dar"]["success"] and not s["der1"]["success"]),
                   ("policy=der1&outcome=failure", lambda s: not s["der1"]["success"]),
                   ("outcome=failure", lambda s: any(not r["success"] for r in s.values())),
                   ("a=der1&b=scan", lambda s: s["der1"]["success"] and not s["scan"]["success"])]
        used = 0
        for fragment, keep in filters:
            want = sum(1 for s in scenes.values() if keep(s))
            if 0 < want < len(scenes):
                dom = loaded("view=scenes&" + fragment)
                check(dom.count("scene-row") == want,
                      f"filter {fragment}: {want} of {len(scenes)} scenes ({dom.count('scene-row')} shown)")
                used += 1
        dom = loaded("view=scenes&occluders=2")
        check(dom.count("scene-row") == 4, "filter occluders=2: 4 scenes")
        check(used > 0, "at least one outcome filter narrows this result's scene list")

        # the scene view: N steps for a rollout of N steps, for every policy on the scene
        (o, k), by = max(scenes.items(), key=lambda kv: max(r["steps"] for r in kv[1].values()))
        dom = loaded(f"view=scene&o={o}&k={k}")
        for p in policies:
            n = by[p]["steps"]
            shown = dom.count("step", **{"data-policy": p})
            check(shown == n, f"scene {o}/{k}: {p} took {n} steps, the page shows {shown}")
            check(dom.count("frame", **{"data-policy": p}) == n + 1,
                  f"scene {o}/{k}: {p} shows its steps and the final view")
        check(max(r["steps"] for r in by.values()) >= 2, "the scene view is checked on a multi-step rollout")

    return check.exit_code("browser test")


if __name__ == "__main__":
    sys.exit(main())
