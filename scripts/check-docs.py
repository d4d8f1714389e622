#!/usr/bin/env python3
"""Fails when the docs cite a repository path that is not there, or show a verb the binaries lack.

Reads README.md, ARCHITECTURE.md and docs/*.md, and checks two things, naming file and line:
- paths: every repository path they cite, in backticks (inline or fenced blocks) or as a link
  target, that starts with one of the repository's folders (`agent/`, `sim/`, `scripts/`,
  `assets/`, `scenarios/`, `docs/`, `.ci/`, `headless-tests/`, `fuzz/`) must exist as a file
  or folder. A link target is read relative to the file that holds it, as Markdown does; any
  other link that is not a URL or an anchor must exist too. `{a,b}` is expanded, a `*` must
  match something, and a path with a placeholder (`<target>`, `FILE`, `N`...) is checked up to
  the folder before it.
- verbs: every command of `aerie` or `aerie-agent` they show (lines of ```sh blocks and inline
  code that start with `aerie `, `aerie-agent `, `target/debug/aerie...`, after any `VAR=value`
  prefix, and `cargo run ... -- VERB ...`) must name a verb, and a nested verb under it, that
  the binary has. The verbs are read from the clap `Subcommand` enums in the binaries' sources
  (variant names in kebab-case, `#[command(subcommand)]` followed to the nested enum), so the
  check needs no build and runs in a second.

Usage: scripts/check-docs.py [ROOT]   (ROOT defaults to the repository)
"""
import glob
import os
import re
import sys

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))

BINARIES = {
    "aerie": "sim/src/bin/aerie",
    "aerie-agent": "agent/src/bin/aerie-agent",
}
# cargo package -> the binary `cargo run -p PACKAGE` runs when no `--bin` is given.
PACKAGE_BINARY = {"aerie-agent": "aerie-agent", "aerie-sim": "aerie"}

TOP_FOLDERS = ("agent", "sim", "scripts", "assets", "scenarios", "docs", ".ci", "headless-tests", "fuzz")
# A repository path: one of the top folders at a word boundary, then path characters.
REPO_PATH = re.compile(r"(?<![\w./~$-])((?:%s)/[\w.\-/{},*<>]*)" % "|".join(re.escape(f) for f in TOP_FOLDERS))
INLINE_CODE = re.compile(r"(`+)(.+?)\1")
LINK = re.compile(r"\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
FENCE = re.compile(r"^\s*(```+|~~~+)\s*([\w+-]*)")
# A path segment that is a placeholder rather than a name: `<x>`, `DIR`, `FILE.csv`, `photo-N.png`
# (but `README.md` and `SOURCES.md` are names).
PLACEHOLDER = re.compile(r"<[^>]*>|^[A-Z][A-Z0-9_]*$|^(FILE|DIR|F|W|NAME)\.\w+$|(^|-)N(\.|$)")


# --- the binaries' verbs -------------------------------------------------------------------------

def strip_rust(src):
    """Rust source with comments and string contents blanked (so braces in them do not count)."""
    out = []
    i, n = 0, len(src)
    while i < n:
        c = src[i]
        if src.startswith("//", i):
            j = src.find("\n", i)
            i = n if j < 0 else j
        elif src.startswith("/*", i):
            j = src.find("*/", i + 2)
            i = n if j < 0 else j + 2
        elif c == '"':
            j = i + 1
            while j < n and src[j] != '"':
                j += 2 if src[j] == "\\" else 1
            out.append('"' + src[i + 1:j].replace("{", " ").replace("}", " ") + '"')
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def matching(src, i):
    """Index just past the bracket that closes the one at `src[i]`."""
    pairs = {"(": ")", "[": "]", "{": "}"}
    stack = []
    j = i
    while j < len(src):
        c = src[j]
        if c in pairs:
            stack.append(pairs[c])
        elif stack and c == stack[-1]:
            stack.pop()
            if not stack:
                return j + 1
        j += 1
    raise ValueError("unbalanced brackets")


def split_top(body, sep=","):
    """`body` cut at `sep` outside any brackets or generics."""
    parts, depth, start = [], 0, 0
    for j, c in enumerate(body):
        if c in "([{<":
            depth += 1
        elif c in ")]}>":
            depth -= 1
        elif c == sep and depth == 0:
            parts.append(body[start:j])
            start = j + 1
    parts.append(body[start:])
    return [p for p in parts if p.strip()]


def kebab(name):
    return re.sub(r"(?<!^)(?=[A-Z])", "-", name).lower()


def leaf_type(ty):
    """`Box<bench_cli::BenchVerb>` -> `BenchVerb`."""
    ty = ty.strip()
    m = re.fullmatch(r"(?:[\w:]*::)?(?:Box|Option)\s*<(.*)>", ty)
    if m:
        return leaf_type(m.group(1))
    return ty.split("::")[-1].strip()


ATTRS = re.compile(r"^\s*((?:#\[[^\]]*(?:\[[^\]]*\][^\]]*)*\]\s*)*)(.*)$", re.S)


def subcommand_field(fields):
    """The type of the field marked `#[command(subcommand)]` among a struct's fields."""
    for field in split_top(fields):
        attrs, rest = ATTRS.match(field).groups()
        if re.search(r"#\[command\([^\]]*\bsubcommand\b", attrs):
            return leaf_type(rest.split(":", 1)[1])
    return None


def read_clap(folder):
    """(root enum, {enum: {verb: nested enum or None}}) from the clap sources in `folder`."""
    enums, root = {}, None
    for path in sorted(glob.glob(os.path.join(ROOT, folder, "**", "*.rs"), recursive=True)):
        with open(path, encoding="utf-8") as f:
            src = strip_rust(f.read())
        for m in re.finditer(r"#\[derive\(([^)]*)\)\]", src):
            derives = {d.strip().split("::")[-1] for d in m.group(1).split(",")}
            head = re.compile(r"(?:\s*#\[[^\]]*\])*\s*(?:pub(?:\([^)]*\))?\s+)?(enum|struct)\s+(\w+)\s*\{")
            h = head.match(src, m.end())
            if not h:
                continue
            open_at = h.end() - 1
            body = src[open_at + 1:matching(src, open_at) - 1]
            if "Subcommand" in derives and h.group(1) == "enum":
                verbs = {}
                for item in split_top(body):
                    attrs, rest = ATTRS.match(item).groups()
                    v = re.match(r"(\w+)\s*(.*)$", rest.strip(), re.S)
                    if not v:
                        continue
                    name = re.search(r"#\[command\([^\]]*\bname\s*=\s*\"([^\"]+)\"", attrs)
                    verb = name.group(1) if name else kebab(v.group(1))
                    tail = v.group(2).strip()
                    nested = None
                    if tail.startswith("(") and re.search(r"#\[command\([^\]]*\bsubcommand\b", attrs):
                        nested = leaf_type(tail[1:-1])
                    elif tail.startswith("{"):
                        nested = subcommand_field(tail[1:-1])
                    verbs[verb] = nested
                enums[h.group(2)] = verbs
            elif "Parser" in derives and h.group(1) == "struct":
                root = subcommand_field(body) or root
    return root, enums


def verb_trees():
    trees = {}
    for binary, folder in BINARIES.items():
        root, enums = read_clap(folder)
        if root not in enums:
            sys.exit(f"check-docs: cannot read the verbs of `{binary}` from {folder}/ (no Subcommand enum `{root}`)")
        trees[binary] = (root, enums)
    return trees


def check_verbs(trees, binary, words, complete):
    """None when `binary words...` names real verbs, else what is wrong. `complete`: a group of
    verbs (`aerie bench`) must be followed by one of them, as on a command line."""
    root, enums = trees[binary]
    enum, said = root, [binary]
    for word in words:
        if enum is None:
            return None
        if word.startswith("-") or word.startswith("[") or not re.match(r"^[a-z][a-z0-9|-]*$", word):
            # An option or a placeholder: nothing more to check.
            return None
        options = word.split("|")
        for option in options:
            if option not in enums[enum]:
                known = ", ".join(sorted(enums[enum]))
                return f"`{' '.join(said)} {option}`: no such verb (the verbs are: {known})"
        said.append(word)
        nested = {enums[enum][o] for o in options}
        enum = nested.pop() if len(nested) == 1 else None
    if enum is not None and complete:
        known = ", ".join(sorted(enums[enum]))
        return f"`{' '.join(said)}` needs a verb after it ({known})"
    return None


def command_words(line):
    """(binary, words after it) for a command line of `aerie` or `aerie-agent`, else None."""
    words = line.strip().lstrip("$ ").split()
    while words and re.match(r"^[A-Z_][A-Z0-9_]*=\S*$", words[0]):
        words = words[1:]
    if not words:
        return None
    first = os.path.basename(words[0])
    if first in BINARIES and (words[0] == first or "/" in words[0]):
        # The binary named alone (`aerie-agent`) is no command.
        return (first, words[1:]) if words[1:] else None
    if words[:2] == ["cargo", "run"] and "--" in words:
        cut = words.index("--")
        opts = words[2:cut]
        binary = None
        if "--bin" in opts and opts.index("--bin") + 1 < len(opts):
            binary = opts[opts.index("--bin") + 1]
        elif "-p" in opts and opts.index("-p") + 1 < len(opts):
            binary = PACKAGE_BINARY.get(opts[opts.index("-p") + 1])
        if binary in BINARIES:
            return binary, words[cut + 1:]
    return None


# --- paths ---------------------------------------------------------------------------------------

def expand(path):
    """`a/{b,c}/d` -> [`a/b/d`, `a/c/d`]."""
    m = re.search(r"\{([^{}]*)\}", path)
    if not m:
        return [path]
    out = []
    for alt in m.group(1).split(","):
        out.extend(expand(path[:m.start()] + alt.strip() + path[m.end():]))
    return out


def path_exists(base, path):
    path = path.rstrip(".,;:")
    parts = path.split("/")
    for k, part in enumerate(parts):
        if PLACEHOLDER.search(part):
            # Checked up to the folder before the placeholder.
            parts = parts[:k]
            break
    path = "/".join(parts)
    if not path:
        return True
    full = os.path.normpath(os.path.join(base, path))
    if "*" in path:
        return bool(glob.glob(full))
    return os.path.exists(full)


def main():
    trees = verb_trees()
    files = [os.path.join(ROOT, "README.md"), os.path.join(ROOT, "ARCHITECTURE.md")]
    files += sorted(glob.glob(os.path.join(ROOT, "docs", "*.md")))
    failures, paths, commands = [], 0, 0

    def fail(rel, number, message):
        failures.append(f"{rel}:{number}: {message}")

    for file in files:
        rel = os.path.relpath(file, ROOT)
        here = os.path.dirname(file)
        with open(file, encoding="utf-8") as f:
            lines = f.read().split("\n")
        fence, fence_lang, pending, pending_at = None, "", "", 0
        for number, line in enumerate(lines, 1):
            m = FENCE.match(line)
            if m and (fence is None or m.group(1)[0] == fence[0]):
                if fence is None:
                    fence, fence_lang = m.group(1), m.group(2)
                else:
                    fence = None
                continue
            code_spans = [line] if fence else [c for _, c in INLINE_CODE.findall(line)]
            for code in code_spans:
                # `{a, b}` is one brace list; a comma outside braces separates two paths.
                code = re.sub(r"\{[^{}]*\}", lambda b: b.group(0).replace(" ", ""), code)
                for raw in REPO_PATH.findall(code):
                    for path in (p for one in split_top(raw) for p in expand(one)):
                        paths += 1
                        if not path_exists(ROOT, path):
                            fail(rel, number, f"`{path}` is not in the repository")
            if not fence:
                for target in LINK.findall(line):
                    if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
                        continue
                    target = target.split("#", 1)[0]
                    paths += 1
                    if target and not path_exists(here, target):
                        fail(rel, number, f"link `{target}` is not in the repository")
            # Commands: fenced sh lines (joined over trailing backslashes) and inline code.
            shown = []
            if fence and fence_lang in ("sh", "bash", "shell", "console", ""):
                text = line.split(" #", 1)[0] if not line.lstrip().startswith("#") else ""
                if pending:
                    pending += " " + text.strip()
                else:
                    pending, pending_at = text, number
                if pending.rstrip().endswith("\\"):
                    pending = pending.rstrip()[:-1]
                    continue
                shown.append((pending_at, pending, True))
                pending = ""
            elif not fence:
                # Inline code may name a group of verbs in prose ("`aerie bench` prints...").
                shown.extend((number, c, False) for c in code_spans)
            for at, text, complete in shown:
                found = command_words(text)
                if found:
                    commands += 1
                    problem = check_verbs(trees, *found, complete)
                    if problem:
                        fail(rel, at, problem)

    for failure in failures:
        print(failure, file=sys.stderr)
    if failures:
        print(f"check-docs: {len(failures)} problem(s) in the docs", file=sys.stderr)
        return 1
    print(f"check-docs: {len(files)} files, {paths} paths and {commands} commands checked, all there")
    return 0


if __name__ == "__main__":
    sys.exit(main())
