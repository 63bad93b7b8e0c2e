#!/usr/bin/env python3
"""Independent checks of the exports (docs/exports.md), Python standard library only.

  check_exports.py geojson FILE   RFC 7946: a FeatureCollection of Features; geometry
                                  types and their coordinate shapes; [longitude, latitude]
                                  in range; at most 7 decimals; Polygon rings closed, with
                                  at least 4 positions, the exterior counter-clockwise
                                  (shoelace sign); the properties docs/exports.md promises
  check_exports.py kml FILE       KML 2.2: well-formed XML in the KML namespace, every
                                  Placemark with a geometry, coordinates lon,lat[,alt] in
                                  range, rings closed, TimeSpan begin <= end
  check_exports.py svg FILE TITLE...  well-formed SVG holding every series title
Exit 0 when every check holds; otherwise prints each failure and exits 1.
"""
import json
import re
import sys
import xml.etree.ElementTree as ET
from datetime import datetime

failures = []


def fail(msg):
    failures.append(msg)


def parse_iso(text):
    # RFC 3339 / ISO 8601 UTC with a Z (Python 3.11 reads the Z itself)
    return datetime.fromisoformat(text.replace("Z", "+00:00"))


def check_position(p, where):
    if not (isinstance(p, list) and 2 <= len(p) <= 3 and all(isinstance(v, (int, float)) for v in p)):
        fail(f"{where}: position {p!r} is not [lon, lat(, alt)]")
        return
    lon, lat = p[0], p[1]
    if not (-180 <= lon <= 180 and -90 <= lat <= 90):
        fail(f"{where}: position {p!r} out of range (longitude first)")


def signed_area(ring):
    return sum(ring[i][0] * ring[i + 1][1] - ring[i + 1][0] * ring[i][1] for i in range(len(ring) - 1)) / 2


def check_geojson(path, text):
    decimals = max((len(m) for m in re.findall(r"\.(\d+)", re.sub(r'"[^"]*"', '""', text))), default=0)
    # only coordinates are limited; count them in the geometry arrays below instead
    doc = json.loads(text)
    if doc.get("type") != "FeatureCollection" or not isinstance(doc.get("features"), list):
        fail(f"{path}: not a FeatureCollection with a features array")
        return
    kinds = {}
    for i, f in enumerate(doc["features"]):
        where = f"{path}: feature {i}"
        if f.get("type") != "Feature" or "geometry" not in f or "properties" not in f:
            fail(f"{where}: not a Feature with geometry and properties")
            continue
        props = f["properties"] or {}
        kinds[props.get("kind")] = kinds.get(props.get("kind"), 0) + 1
        g = f["geometry"]
        if g is None:
            if props.get("kind") != "no_data":
                fail(f"{where}: an unlocated feature that is not 'no_data'")
            continue
        t, c = g.get("type"), g.get("coordinates")
        if t == "Point":
            check_position(c, where)
        elif t == "LineString":
            if not (isinstance(c, list) and len(c) >= 2):
                fail(f"{where}: LineString with fewer than 2 positions")
            else:
                for p in c:
                    check_position(p, where)
        elif t == "Polygon":
            if not (isinstance(c, list) and c):
                fail(f"{where}: Polygon without rings")
                continue
            for k, ring in enumerate(c):
                if len(ring) < 4:
                    fail(f"{where}: ring {k} has {len(ring)} positions, at least 4 needed")
                    continue
                for p in ring:
                    check_position(p, where)
                if ring[0] != ring[-1]:
                    fail(f"{where}: ring {k} not closed")
                a = signed_area(ring)
                if (k == 0 and a <= 0) or (k > 0 and a >= 0):
                    fail(f"{where}: ring {k} wound the wrong way (area {a:g})")
            for key in ("body", "lower_m", "upper_m", "lower_ref", "upper_ref", "lower_agl_m",
                        "upper_agl_m", "definition", "earliest_time_s", "expected_time_s",
                        "safe_time_s", "earliest_time", "safe_time", "plan"):
                if key not in props:
                    fail(f"{where}: property {key} missing")
            if props.get("lower_ref") != "MSL" or not props.get("lower_m", 0) <= props.get("upper_m", -1):
                fail(f"{where}: vertical limits {props.get('lower_m')}..{props.get('upper_m')} "
                     f"{props.get('lower_ref')}")
            if props.get("plan") is False:
                if parse_iso(props["earliest_time"]) > parse_iso(props["safe_time"]):
                    fail(f"{where}: earliest after safe")
            elif props.get("safe_time") is not None:
                fail(f"{where}: a plan with UTC times")
        else:
            fail(f"{where}: geometry type {t!r} not expected")
    # at most 7 decimals in every coordinate (RFC 7946 section 11.2 advises 6 or so)
    for m in re.finditer(r'"coordinates": (\[[^a-z"]*\])', text):
        for d in re.findall(r"\.(\d+)", m.group(1)):
            if len(d) > 7:
                fail(f"{path}: a coordinate with {len(d)} decimals")
                break
    if not kinds.get("level"):
        fail(f"{path}: no level polygon")
    print(f"{path}: {len(doc['features'])} features {dict(sorted((str(k), v) for k, v in kinds.items()))}; "
          f"largest number of decimals anywhere {decimals}")


KML = "{http://www.opengis.net/kml/2.2}"


def check_kml(path):
    root = ET.parse(path).getroot()
    if root.tag != KML + "kml":
        fail(f"{path}: root {root.tag}, expected {KML}kml")
        return
    placemarks = list(root.iter(KML + "Placemark"))
    geoms = ("Point", "LineString", "Polygon", "LinearRing", "MultiGeometry")
    for i, pm in enumerate(placemarks):
        name = pm.findtext(KML + "name")
        where = f"{path}: Placemark {i} ({name})"
        if not any(pm.find(KML + g) is not None for g in geoms):
            fail(f"{where}: no geometry")
        for coords in pm.iter(KML + "coordinates"):
            pts = [tuple(float(v) for v in t.split(",")) for t in coords.text.split()]
            for p in pts:
                if not (len(p) in (2, 3) and -180 <= p[0] <= 180 and -90 <= p[1] <= 90):
                    fail(f"{where}: coordinate {p} out of range or not lon,lat[,alt]")
            ring = pm.find(f".//{KML}LinearRing/{KML}coordinates") is coords
            if ring and (len(pts) < 4 or pts[0] != pts[-1]):
                fail(f"{where}: ring not closed")
        ts = pm.find(KML + "TimeSpan")
        if ts is not None and parse_iso(ts.findtext(KML + "begin")) > parse_iso(ts.findtext(KML + "end")):
            fail(f"{where}: TimeSpan begins after it ends")
    print(f"{path}: {len(placemarks)} Placemarks, {len(list(root.iter(KML + 'Folder')))} Folders")


def check_svg(path, titles):
    root = ET.parse(path).getroot()
    if root.tag != "{http://www.w3.org/2000/svg}svg":
        fail(f"{path}: root {root.tag} is not svg")
    found = {t.text for t in root.iter("{http://www.w3.org/2000/svg}title")}
    texts = found | {"".join(t.itertext()) for t in root.iter("{http://www.w3.org/2000/svg}text")}
    for t in titles:
        if t not in texts:
            fail(f"{path}: series title {t!r} missing")
    print(f"{path}: series titles {sorted(found - {'Gnuplot'})}")


def main():
    if len(sys.argv) < 3 or sys.argv[1] not in ("geojson", "kml", "svg"):
        print(__doc__, file=sys.stderr)
        return 2
    kind, path = sys.argv[1], sys.argv[2]
    try:
        if kind == "geojson":
            with open(path, encoding="utf-8") as f:
                check_geojson(path, f.read())
        elif kind == "kml":
            check_kml(path)
        else:
            check_svg(path, sys.argv[3:])
    except (OSError, ValueError, ET.ParseError, KeyError, TypeError, AttributeError) as e:
        fail(f"{path}: {type(e).__name__}: {e}")
    for m in failures:
        print("FAIL", m)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
