#!/usr/bin/python3
"""Every relative link of README.md and docs/*.md resolves: the file (or folder) exists, and a
`#fragment` into a Markdown file names one of its headings (GitHub's anchors: lower case,
punctuation dropped, spaces to hyphens, repeats numbered -1, -2, ...). Links to the web are not
fetched. Prints each broken link and exits 1; stdlib only.

    doc_links_test.py <source dir>
"""
import os
import re
import sys

# [text](target) and ![alt](target); the target ends at the first space or ")"
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
HEADING = re.compile(r"^#{1,6}\s+(.*?)\s*#*\s*$")
FENCE = re.compile(r"^\s*(```|~~~)")


def prose_lines(path):
    """The file's lines outside fenced code blocks, with their numbers."""
    inside = False
    for number, line in enumerate(open(path, encoding="utf-8"), 1):
        if FENCE.match(line):
            inside = not inside
            continue
        if not inside:
            yield number, line


def anchor(heading):
    """GitHub's anchor of a heading's text."""
    text = re.sub(r"`|\*\*|__", "", heading)
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)  # a link keeps its text
    text = re.sub(r"[^\w\- ]", "", text.strip().lower())
    return text.replace(" ", "-")


def anchors(path):
    seen, out = {}, set()
    for _, line in prose_lines(path):
        m = HEADING.match(line)
        if m:
            a = anchor(m.group(1))
            n = seen.get(a, 0)
            seen[a] = n + 1
            out.add(a if n == 0 else f"{a}-{n}")
    return out


def broken_links(path):
    base = os.path.dirname(path)
    for number, line in prose_lines(path):
        for target in LINK.findall(re.sub(r"`[^`]*`", "", line)):
            if re.match(r"^[a-z]+:", target):  # http:, https:, mailto:
                continue
            file_part, _, fragment = target.partition("#")
            resolved = os.path.normpath(os.path.join(base, file_part)) if file_part else path
            if not os.path.exists(resolved):
                yield number, target, "no such file"
            elif fragment and resolved.endswith(".md") and fragment not in anchors(resolved):
                yield number, target, f"no heading #{fragment} in {os.path.basename(resolved)}"


def main():
    root = sys.argv[1]
    docs = os.path.join(root, "docs")
    pages = [os.path.join(root, "README.md")] + sorted(
        os.path.join(docs, f) for f in os.listdir(docs) if f.endswith(".md"))
    failures, links = 0, 0
    for page in pages:
        for number, target, why in broken_links(page):
            print(f"{os.path.relpath(page, root)}:{number}: {target}: {why}")
            failures += 1
        links += sum(len(LINK.findall(re.sub(r"`[^`]*`", "", line)))
                     for _, line in prose_lines(page))
    print(f"{links} links in {len(pages)} pages, {failures} broken")
    return 1 if failures or links == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
