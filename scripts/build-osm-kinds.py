#!/usr/bin/env python3
"""Builds assets/osm-kinds/{kinds,brands}.tsv from OpenStreetMap's own tagging model.

The words people use for kinds of place ("drug store", "chemist", "Chinese") come from the iD
editor's tagging schema (@openstreetmap/id-tagging-schema, ISC): each preset's
English name, aliases and search terms, its tag values, and the options of the `cuisine` and
`religion` fields. Brand names ("CVS", "Walgreens") come from the name-suggestion-index (BSD-3),
so a landmark called by a brand is known to be of its brand's kind even where the map has no
kind tags. Both packages are fetched from the npm registry at pinned versions and checked by
sha256; the tables are committed, so nothing is fetched at build or run time.

    scripts/build-osm-kinds.py            # fetch, check, write the tables
    scripts/build-osm-kinds.py --check    # fail if the committed tables differ from a rebuild

kinds.tsv:  phrase <TAB> alternatives
            phrase: lower-case words separated by single spaces (accents folded);
            alternatives: `|`-separated, each a `&`-joined conjunction of key=value tags and
            its strength after `@` (none: 1): 1 for a preset's name, alias, tag value or field
            option, 0.5 for a search term or the last word of a preset's name (iD's terms help
            search, they are not all synonyms).
            A line `#generic <TAB> words` lists the words that end the names of many presets
            ("store", "office"): they name no kind, but may follow a kind word ("chinese
            restaurant", "medicine store").
brands.tsv: name <TAB> alternatives   (a brand's display and match names, lower-case).
"""
import hashlib, io, json, os, re, sys, tarfile, unicodedata, urllib.request

ID = ("@openstreetmap/id-tagging-schema", "7.4.0",
      "https://registry.npmjs.org/@openstreetmap/id-tagging-schema/-/id-tagging-schema-7.4.0.tgz",
      "eee8af81b72b00973cda90107c52ab9d6152a5cd50a542c89922135403187142")
NSI = ("name-suggestion-index", "9.0.20261121",
       "https://registry.npmjs.org/name-suggestion-index/-/name-suggestion-index-9.0.20261121.tgz",
       "59d69ea5d7fe24a19e2fb6b9f56352a680e8ba53be14218893b5883384a93439")
# Keys whose values say what kind of place a landmark is.
KIND_KEYS = {"amenity", "shop", "tourism", "leisure", "historic", "craft", "office",
             "healthcare", "cuisine", "religion", "building", "man_made", "railway",
             "public_transport", "aeroway", "emergency", "club", "sport", "landuse", "natural",
             "waterway", "bridge", "place"}
# Regions whose brands are kept: the whole world, the Americas and Europe (our maps and the
# cities people fly over in English); brands of one other country only are left out to keep
# the table small.
REGIONS = {"001", "019", "021", "150", "us", "ca", "gb", "ie", "au", "nz", "pt", "fr", "mc",
           "es", "it", "de", "nl", "be", "ch"}
# A word that ends the names of this many presets of different kinds is generic.
GENERIC_HEAD_PRESETS = 5
HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "assets", "osm-kinds")


def fetch(pkg):
    name, version, url, sha = pkg
    cache = os.path.join(os.path.expanduser("~/.cache/aerie/npm"), os.path.basename(url))
    if os.path.exists(cache):
        data = open(cache, "rb").read()
    else:
        data = urllib.request.urlopen(url, timeout=120).read()
    got = hashlib.sha256(data).hexdigest()
    if got != sha:
        sys.exit(f"{name}@{version}: sha256 {got}, expected {sha}")
    os.makedirs(os.path.dirname(cache), exist_ok=True)
    tmp = f"{cache}.{os.getpid()}.tmp"
    open(tmp, "wb").write(data)
    os.replace(tmp, cache)
    return tarfile.open(fileobj=io.BytesIO(data))


def member(tar, path):
    return json.load(tar.extractfile(tar.getmember(path)))


def words(text):
    """Lower-case words with accents folded, as the resolver's `lexical::words` reads them."""
    folded = unicodedata.normalize("NFKD", text)
    folded = "".join(c for c in folded if not unicodedata.combining(c)).lower()
    folded = folded.replace("'", "").replace("’", "")
    return " ".join(re.findall(r"[a-z0-9]+", folded))


def kind_tags(tags):
    """The preset's tags that say its kind; None when it is generic (a `*` or `yes` value)."""
    kept = {k: v for k, v in tags.items() if k in KIND_KEYS}
    if not kept or any(v in ("*", "yes") or "|" in v for v in kept.values()):
        return None
    return "&".join(f"{k}={v}" for k, v in sorted(kept.items()))


def build_kinds(tar):
    presets = member(tar, "package/dist/presets.json")
    en = member(tar, "package/dist/translations/en.json")["en"]["presets"]
    phrases = {}  # phrase -> {alternative: strength}

    def add(text, alt, strength):
        p = words(text)
        if not p or not alt or len(p) > 40 or any(w.isdigit() for w in p.split(" ")):
            return
        alts = phrases.setdefault(p, {})
        alts[alt] = max(alts.get(alt, 0.0), strength)

    # Unsearchable presets count too: iD hides some from its search box (amenity=school, say,
    # behind its grounds) but their names are still what people call the place.
    for key, preset in presets.items():
        alt = kind_tags(preset.get("tags", {}))
        if alt is None:
            continue
        text = en["presets"].get(key, {})
        if "name" in text:
            add(text["name"], alt, 1.0)
        for a in text.get("aliases", []) or []:
            add(a, alt, 1.0)
        terms = text.get("terms", [])
        if isinstance(terms, str):
            terms = terms.split(",")
        for t in terms:
            add(t, alt, 0.5)
        # The values of the kind keys only: `bicycle_parking=building` says how the racks are
        # housed, not that the place is a building.
        for k, v in preset["tags"].items():
            if k in KIND_KEYS and v not in ("*", "yes"):
                add(v.replace("_", " "), alt, 1.0)
    # A preset name's last word is what people call the thing ("Christian Church" -> "church"),
    # unless it ends many names ("store", "office", "area"): such a word says no kind.
    heads = {}
    for key, preset in presets.items():
        name = en["presets"].get(key, {}).get("name")
        alt = kind_tags(preset.get("tags", {}))
        if name and alt:
            heads.setdefault(words(name).split(" ")[-1], set()).add(alt)
    generic = {w for w, alts in heads.items() if len(alts) >= GENERIC_HEAD_PRESETS}
    for w, alts in heads.items():
        if w not in generic:
            for alt in alts:
                add(w, alt, 0.5)
    for p in list(phrases):
        if p in generic:
            phrases[p] = {a: s for a, s in phrases[p].items() if s >= 1.0}
            if not phrases[p]:
                del phrases[p]
    for field in ("cuisine", "religion"):
        for value, label in en["fields"][field].get("options", {}).items():
            if isinstance(label, dict):
                label = label.get("title", "")
            add(label, f"{field}={value}", 1.0)
    # A phrase's alternatives each keep their best strength; the phrase's strength is the best
    # of them (a name somewhere beats a search term elsewhere).
    lines = ["#generic\t" + " ".join(sorted(generic))]
    for p in sorted(phrases):
        alts = phrases[p]
        # An alternative that asks for more than another one, at no more strength, is implied.
        kept = sorted(a for a, s in alts.items() if not any(
            b != a and set(b.split("&")) < set(a.split("&")) and alts[b] >= s for b in alts))
        lines.append(p + "\t" + "|".join(a if alts[a] >= 1.0 else f"{a}@{alts[a]:g}" for a in kept))
    return lines


def build_brands(tar):
    nsi = member(tar, "package/dist/json/nsi.json")["nsi"]
    brands = {}
    for path, entry in nsi.items():
        if not path.startswith("brands/"):
            continue
        for item in entry["items"]:
            include = {i for i in item.get("locationSet", {}).get("include", []) if isinstance(i, str)}
            if not include & REGIONS:
                continue
            alt = kind_tags(item.get("tags", {}))
            if alt is None:
                continue
            for name in [item.get("displayName", "")] + item.get("matchNames", []):
                n = words(name)
                if len(n) >= 3:
                    brands.setdefault(n, set()).add(alt)
    return [f"{n}\t{'|'.join(sorted(a))}" for n, a in sorted(brands.items())]


def main():
    check = "--check" in sys.argv[1:]
    header = lambda pkg: f"# built by scripts/build-osm-kinds.py from {pkg[0]}@{pkg[1]}"
    tables = {
        "kinds.tsv": [header(ID)] + build_kinds(fetch(ID)),
        "brands.tsv": [header(NSI)] + build_brands(fetch(NSI)),
    }
    bad = []
    for name, lines in tables.items():
        path = os.path.join(OUT, name)
        text = "\n".join(lines) + "\n"
        if check:
            if not os.path.exists(path) or open(path, encoding="utf-8").read() != text:
                bad.append(path)
            continue
        tmp = f"{path}.{os.getpid()}.tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
        print(f"wrote {path}: {len(lines) - 1} rows, {len(text.encode()) // 1024} KiB")
    if bad:
        sys.exit(f"out of date (run scripts/build-osm-kinds.py): {', '.join(bad)}")


if __name__ == "__main__":
    main()
