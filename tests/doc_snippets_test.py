"""Every ```python snippet of README.md and docs/*.md runs as written: a page's snippets in
order, in one fresh interpreter per page (a later snippet may use what an earlier one made),
in a scratch folder, with the built package and the vendored gymnasium importable.

    doc_snippets_test.py <source dir> <build/python dir>
"""
import glob
import os
import re
import subprocess
import sys
import tempfile

source, package = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
vendor = os.path.join(source, "..", "shared", "vendor")
pages = [os.path.join(source, "README.md")] + sorted(glob.glob(os.path.join(source, "docs", "*.md")))
failed, ran = [], 0
for page in pages:
    with open(page) as f:
        snippets = re.findall(r"^```python\n(.*?)^```$", f.read(), re.S | re.M)
    if not snippets:
        continue
    have_gymnasium = os.path.isdir(os.path.join(vendor, "gymnasium"))
    if not have_gymnasium:
        try:
            import gymnasium  # noqa: F401
            have_gymnasium = True
        except ImportError:
            pass
    if not have_gymnasium:
        # gymnasium's snippets need gymnasium (vendored beside the project for the tests)
        skipped = [x for x in snippets if "gymnasium" in x]
        snippets = [x for x in snippets if "gymnasium" not in x]
        if skipped:
            print(f"doc_snippets: {os.path.relpath(page, source)}: {len(skipped)} gymnasium "
                  "snippet(s) skipped (gymnasium not importable)")
    code = "\n".join(snippets)
    path = [package] + ([vendor] if os.path.isdir(os.path.join(vendor, "gymnasium")) else [])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(path))
    with tempfile.TemporaryDirectory() as scratch:
        p = subprocess.run([sys.executable, "-c", code], cwd=scratch, env=env,
                           capture_output=True, text=True, timeout=600)
    ran += len(snippets)
    name = os.path.relpath(page, source)
    if p.returncode != 0:
        failed.append(name)
        print(f"doc_snippets: {name}: its snippets failed:\n{p.stderr[-3000:]}", file=sys.stderr)
    else:
        print(f"doc_snippets: {name}: {len(snippets)} snippet(s) ran")
if failed or ran == 0:
    sys.exit(f"doc_snippets: failed in {', '.join(failed) or 'no page (no snippet found)'}")
print(f"doc_snippets ok: {ran} snippets")
