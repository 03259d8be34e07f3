"""hedge export checked from outside: each format parsed by the library a user would read it
with (python3-geojson, python3-yaml) and compared with the plan JSON's own waypoints, routes and
the robots' speeds, re-derived here from the motion rules of docs/model.md (drive straight at
full speed, wait at the waypoint until the checkpoint). Needs $HEDGE and $SCENARIOS."""
import csv
import io
import json
import math
import os
import re
import subprocess
import sys
import tempfile

import geojson
import yaml

HEDGE = os.environ["HEDGE"]
SCENARIOS = os.environ["SCENARIOS"]
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)


def run(*args, status=0):
    result = subprocess.run([HEDGE, *args], capture_output=True, text=True)
    check(result.returncode == status,
          f"hedge {' '.join(args)}: exit {result.returncode}, expected {status}: {result.stderr}")
    return result


def plan(scenario, directory):
    path = os.path.join(directory, os.path.basename(scenario) + ".plan.json")
    with open(path, "w") as out:
        out.write(run("plan", scenario, "--json").stdout)
    with open(path) as f:
        return path, json.load(f)


# --- the motion rules, re-derived from the plan JSON --------------------------------------

def legs_of(doc, leaf, robot):
    """[(start, end, from, to)] and the end time of `robot` along the branch to `leaf`."""
    nodes = {n["id"]: n for n in doc["nodes"]}
    speed = {r["name"]: r["speed"] for r in doc["input"]["robots"]}[robot]
    dest = {d["name"]: d["position"] for d in doc["input"]["destinations"]}
    path = []
    node = nodes[leaf]
    while node is not None:
        path.append(node)
        node = nodes[node["parent"]] if node["parent"] is not None else None
    path.reverse()
    legs, end = [], 0.0
    for node, child in zip(path, path[1:]):
        if robot not in node["alive"]:
            return legs, end
        a, b = node["positions"][robot], node["waypoints"][robot]
        if robot in child["dead"]:
            return legs, node["time"]
        if robot in node["finishing"]:
            arrival = node["time"] + math.dist(a, b) / speed
            legs.append((node["time"], arrival, a, b))
            return legs, arrival
        legs.append((node["time"], child["time"], a, b))
        end = child["time"]
    last = path[-1]
    if robot in last["alive"]:
        end = last["time"]
        for outcome in doc["outcomes"]:
            if outcome["node"] != leaf:
                continue
            for route in outcome["routes"]:
                if route["robot"] == robot:
                    legs.append((last["time"], route["arrival"], last["positions"][robot],
                                 dest[route["destination"]]))
                    end = route["arrival"]
    return legs, end


def position(doc, legs, robot, t):
    start = {r["name"]: r["start"] for r in doc["input"]["robots"]}[robot]
    speed = {r["name"]: r["speed"] for r in doc["input"]["robots"]}[robot]
    if not legs:
        return start
    if t <= legs[0][0]:
        return legs[0][2]
    for s, e, a, b in legs:
        if t > e:
            continue
        length = math.dist(a, b)
        driven = (t - s) * speed
        if driven >= length or length == 0:
            return b
        return [a[0] + (b[0] - a[0]) * driven / length, a[1] + (b[1] - a[1]) * driven / length]
    return legs[-1][3]


def leaves(doc):
    parents = {n["parent"] for n in doc["nodes"]}
    return [n for n in doc["nodes"] if n["id"] not in parents]


def check_trajectory(scenario, directory, rate):
    path, doc = plan(scenario, directory)
    text = run("export", path, "--format", "trajectory", "--rate", str(rate)).stdout
    rows = list(csv.DictReader(io.StringIO(text)))
    check(text.startswith("branch,robot,t,x,y\n"), f"{scenario}: trajectory header")
    by_track = {}
    for row in rows:
        by_track.setdefault((int(row["branch"]), row["robot"]), []).append(row)
    robots = [r["name"] for r in doc["input"]["robots"]]
    speeds = {r["name"]: r["speed"] for r in doc["input"]["robots"]}
    expected_tracks = {(leaf["id"], r) for leaf in leaves(doc) for r in robots}
    check(set(by_track) == expected_tracks,
          f"{scenario}: one track per branch and robot ({len(by_track)} vs {len(expected_tracks)})")
    for (leaf, robot), track in by_track.items():
        legs, end = legs_of(doc, leaf, robot)
        times = [float(r["t"]) for r in track]
        # The sample grid, then the end of the motion.
        grid = [i / rate for i in range(len(times))]
        ok_grid = all(abs(a - b) < 1e-9 for a, b in zip(times[:-1], grid[:-1]))
        check(ok_grid and abs(times[-1] - end) < 1e-9 * max(1, end) + 1 / rate,
              f"{scenario} branch {leaf} {robot}: sample times {times[:3]}... end {times[-1]} vs {end}")
        check(abs(times[-1] - end) < 1e-9 * max(1, end),
              f"{scenario} branch {leaf} {robot}: last sample at {times[-1]}, motion ends at {end}")
        for i, row in enumerate(track):
            p = (float(row["x"]), float(row["y"]))
            q = position(doc, legs, robot, float(row["t"]))
            check(math.dist(p, q) < 1e-9 * (1 + math.hypot(*q)),
                  f"{scenario} branch {leaf} {robot} t={row['t']}: at {p}, expected {q}")
            if i > 0:
                dt = float(row["t"]) - float(track[i - 1]["t"])
                step = math.dist(p, (float(track[i - 1]["x"]), float(track[i - 1]["y"])))
                check(step <= speeds[robot] * dt * (1 + 1e-9) + 1e-12,
                      f"{scenario} branch {leaf} {robot}: {step} in {dt} beats speed {speeds[robot]}")
        # Every waypoint of the branch is where the robot is at its checkpoint.
        for s, e, a, b in legs:
            if abs(e * rate - round(e * rate)) < 1e-9:
                row = [r for r in track if abs(float(r["t"]) - e) < 1e-9]
                check(row and math.dist((float(row[0]["x"]), float(row[0]["y"])), b) < 1e-9,
                      f"{scenario} branch {leaf} {robot}: not at its waypoint {b} at {e}")
    return path, doc


def check_geojson(path, doc, name):
    text = run("export", path, "--format", "geojson").stdout
    collection = geojson.loads(text)
    check(collection.is_valid, f"{name}: GeoJSON invalid: {collection.errors()}")
    # python-geojson rounds coordinates to 6 decimals; the values are compared unrounded.
    features = json.loads(text)["features"]
    starts = {f["properties"]["robot"]: f["geometry"]["coordinates"] for f in features
              if f["properties"]["feature"] == "start"}
    for robot in doc["input"]["robots"]:
        check(starts.get(robot["name"]) == robot["start"], f"{name}: start of {robot['name']}")
    lines = [f for f in features if f["geometry"]["type"] == "LineString"]
    decisions = sum(len(n["alive"]) for n in doc["nodes"] if n["kind"] == "decision")
    routes = sum(len(o["routes"]) for o in doc["outcomes"])
    check(len(lines) == decisions + routes,
          f"{name}: {len(lines)} lines, expected {decisions} decision legs + {routes} routes")
    nodes = {n["id"]: n for n in doc["nodes"]}
    for f in lines:
        p = f["properties"]
        node = nodes[p["node"]]
        check(abs(p["probability"] - node["probability"]) < 1e-15 and p["alive"] == node["alive"],
              f"{name}: node {p['node']}: properties do not match the plan")
        if p["feature"] in ("waypoint", "finish"):
            check(f["geometry"]["coordinates"] == [node["positions"][p["robot"]],
                                                   node["waypoints"][p["robot"]]],
                  f"{name}: node {p['node']} {p['robot']}: line is not position -> waypoint")
    # The root's expected reward is the plan's.
    root = [f for f in lines if f["properties"]["node"] == 0]
    if root:
        check(abs(root[0]["properties"]["expected_reward"] - doc["expected_reward"]) < 1e-9,
              f"{name}: root expected_reward {root[0]['properties']['expected_reward']}")


def check_ros_path(path, doc, name, rate):
    text = run("export", path, "--format", "ros-path", "--rate", str(rate)).stdout
    documents = [d for d in yaml.safe_load_all(text) if d is not None]
    robots = [r["name"] for r in doc["input"]["robots"]]
    check(len(documents) == len(robots), f"{name}: {len(documents)} paths for {len(robots)} robots")
    best = max(leaves(doc), key=lambda n: n["probability"])
    for robot, message in zip(robots, documents):
        check(message["header"]["frame_id"] == "map", f"{name}: frame_id")
        legs, end = legs_of(doc, best["id"], robot)
        last = -1.0
        for pose in message["poses"]:
            stamp = pose["header"]["stamp"]
            t = stamp["sec"] + stamp["nanosec"] * 1e-9
            check(0 <= stamp["nanosec"] < 1e9 and t > last, f"{name}: stamps must increase")
            last = t
            p = pose["pose"]["position"]
            q = position(doc, legs, robot, t)
            check(math.dist((p["x"], p["y"]), q) < 1e-6 * (1 + math.hypot(*q)),
                  f"{name} {robot} t={t}: pose {p} expected {q}")
            o = pose["pose"]["orientation"]
            check(abs(o["z"] ** 2 + o["w"] ** 2 - 1) < 1e-9, f"{name}: unit quaternion")
        check(abs(last - end) < 1e-6, f"{name} {robot}: path ends at {last}, motion at {end}")


# --- geodetic frames ---------------------------------------------------------------------

def enu(lat, lon, origin):
    """WGS84 [lat, lon] (height 0) in metres east and north of `origin`: the ECEF difference
    rotated into the origin's east-north-up axes, written here from the textbook formulas."""
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)

    def ecef(phi, lam):
        phi, lam = math.radians(phi), math.radians(lam)
        n = a / math.sqrt(1 - e2 * math.sin(phi) ** 2)
        return (n * math.cos(phi) * math.cos(lam), n * math.cos(phi) * math.sin(lam),
                n * (1 - e2) * math.sin(phi))

    x, y, z = ecef(lat, lon)
    x0, y0, z0 = ecef(*origin)
    dx, dy, dz = x - x0, y - y0, z - z0
    phi0, lam0 = math.radians(origin[0]), math.radians(origin[1])
    east = -math.sin(lam0) * dx + math.cos(lam0) * dy
    north = (-math.sin(phi0) * math.cos(lam0) * dx - math.sin(phi0) * math.sin(lam0) * dy
             + math.cos(phi0) * dz)
    return east, north


def check_geodetic(directory):
    name = "field_mdrs.yaml"
    scenario_path = os.path.join(SCENARIOS, name)
    scenario = yaml.safe_load(open(scenario_path))
    origin = scenario["frame"]["origin"]
    path, doc = plan(scenario_path, directory)
    check(doc["input"]["frame"] == {"type": "geodetic", "origin": origin}, f"{name}: input.frame")
    # The plan JSON and the text print positions as the file does: [lat, lon].
    for robot, given in zip(doc["input"]["robots"], scenario["robots"]):
        check(math.dist(robot["start"], given["start"]) < 1e-11,
              f"{name}: input start {robot['start']} vs {given['start']}")
    text = run("plan", scenario_path).stdout
    check("( 38.40" in text and "-110.7" in text, f"{name}: plan text in degrees:\n{text[:600]}")
    # GeoJSON: valid, [lon, lat] order, the starts where the file puts them (within 1 mm).
    raw = run("export", path, "--format", "geojson").stdout
    check(geojson.loads(raw).is_valid, f"{name}: GeoJSON invalid")
    features = json.loads(raw)["features"]
    for f in features:
        if f["properties"]["feature"] == "start":
            lon, lat = f["geometry"]["coordinates"]
            given = [r["start"] for r in scenario["robots"] if r["name"] == f["properties"]["robot"]][0]
            check(math.dist(enu(lat, lon, origin), enu(*given, origin)) < 1e-3,
                  f"{name}: GeoJSON start {lat, lon} vs {given}")
    # The trajectory's degrees, projected here, are the ROS path's metres (within 1 mm).
    best = max(leaves(doc), key=lambda n: n["probability"])["id"]
    rows = list(csv.DictReader(io.StringIO(run(
        "export", path, "--format", "trajectory", "--rate", "0.1", "--branch", str(best)).stdout)))
    check(rows and "lat" in rows[0], f"{name}: trajectory columns lat, lon")
    paths = [d for d in yaml.safe_load_all(run("export", path, "--format", "ros-path", "--rate",
                                                "0.1").stdout) if d is not None]
    robots = [r["name"] for r in doc["input"]["robots"]]
    worst = 0.0
    for robot, message in zip(robots, paths):
        track = [r for r in rows if r["robot"] == robot]
        check(len(track) == len(message["poses"]), f"{name} {robot}: as many poses as rows")
        for row, pose in zip(track, message["poses"]):
            e, n = enu(float(row["lat"]), float(row["lon"]), origin)
            p = pose["pose"]["position"]
            worst = max(worst, math.dist((e, n), (p["x"], p["y"])))
    check(worst < 1e-3, f"{name}: trajectory degrees vs ROS metres differ by {worst} m")
    # hedge view draws lengths (reach discs), so its page holds the plan in metres, said so:
    # every node's positions are the plan's degrees projected here (within 1 mm).
    page = os.path.join(directory, "mdrs.html")
    run("view", path, "-o", page)
    embedded = re.search(r'<script id="plan-data" type="application/json">(.*?)</script>',
                         open(page).read(), re.S)
    viewed = json.loads(embedded.group(1))
    check("metres east and north of" in viewed.get("plane", ""), f"{name}: view says its plane")
    far = 0.0
    for node, shown in zip(doc["nodes"], viewed["nodes"]):
        for robot, at in node.get("positions", {}).items():
            far = max(far, math.dist(enu(*at, origin), shown["positions"][robot]))
    check(far < 1e-3, f"{name}: the viewer's metres differ from the plan's degrees by {far} m")
    # The saved plan reads back (simulate --plan recomputes its exact value).
    run("simulate", "--plan", path, "--trials", "2000")
    # Bad frames and positions: exit 1 naming the value.
    for edit, words in (("origin: [38.40640, -110.79190]", "origin: [95.0, -110.79190]"),
                        ("start: [38.40640, -110.79190]", "start: [38.40640, -190.5]"),
                        ("type: geodetic", "type: utm")):
        bad = os.path.join(directory, "bad_frame.yaml")
        open(bad, "w").write(open(scenario_path).read().replace(edit, words))
        result = run("plan", bad, status=1)
        expected = {"origin: [95.0, -110.79190]": "latitude 95 out of range",
                    "start: [38.40640, -190.5]": "robots[0].start = [38.4064, -190.5]: longitude -190.5",
                    "type: utm": "frame.type = utm: must be plane or geodetic"}[words]
        check(expected in result.stderr and result.stdout == "",
              f"{words}: stderr {result.stderr!r}")


with tempfile.TemporaryDirectory() as directory:
    check_geodetic(directory)
    for scenario, rate in (("early_finish.yaml", 10), ("three_robots.yaml", 4),
                           ("thesis_exp1.yaml", 3)):
        path, doc = check_trajectory(os.path.join(SCENARIOS, scenario), directory, rate)
        check_geojson(path, doc, scenario)
        check_ros_path(path, doc, scenario, rate)

    path = os.path.join(directory, "early_finish.yaml.plan.json")
    # -o writes the file and nothing half-written is left on failure.
    out = os.path.join(directory, "out.geojson")
    run("export", path, "--format", "geojson", "-o", out)
    check(geojson.load(open(out)).is_valid, "-o: the file is valid GeoJSON")
    # --min-probability keeps only the likelier branches; --branch one.
    doc = json.load(open(path))
    cut = sorted(n["probability"] for n in leaves(doc))[-3]
    rows = list(csv.DictReader(io.StringIO(run("export", path, "--format", "trajectory",
                                               "--min-probability", repr(cut)).stdout)))
    kept = {int(r["branch"]) for r in rows}
    check(kept == {n["id"] for n in leaves(doc) if n["probability"] >= cut},
          f"--min-probability {cut}: kept {sorted(kept)}")
    leaf = leaves(doc)[0]["id"]
    rows = list(csv.DictReader(io.StringIO(run("export", path, "--format", "trajectory",
                                               "--branch", str(leaf)).stdout)))
    check({int(r["branch"]) for r in rows} == {leaf}, "--branch: only that branch")

    # Bad input: exit 1, the value named, nothing on stdout, no file.
    bad = os.path.join(directory, "bad.csv")
    for args, words in ((["--format", "trajectory", "--rate", "0"], "--rate = 0"),
                        (["--format", "trajectory", "--rate", "-3"], "--rate = -3"),
                        (["--format", "kml"], "'kml'"),
                        (["--format", "trajectory", "--min-probability", "2"],
                         "--min-probability = 2"),
                        (["--format", "ros-path", "--branch", "0"], "branch = 0")):
        result = run("export", path, *args, "-o", bad, status=1)
        check(words in result.stderr and result.stdout == "" and not os.path.exists(bad),
              f"export {args}: stderr {result.stderr!r}, stdout {result.stdout!r}")
    result = run("export", os.path.join(SCENARIOS, "early_finish.yaml"), "--format", "geojson",
                 status=1)
    check("early_finish.yaml" in result.stderr and result.stdout == "",
          f"a scenario instead of a plan: {result.stderr!r}")

    # Issue 22's rough edges: a plan given to `hedge plan`, and counts of one.
    result = run("plan", path, status=1)
    check("this is a plan" in result.stderr and "--plan" in result.stderr and result.stdout == "",
          f"plan PLAN.json: {result.stderr!r}")
    lone = os.path.join(directory, "lone.yaml")
    open(lone, "w").write("checkpoints: [1.0]\nrobots:\n  - {name: r1, start: [0, 0], "
                          "failure_rate: 0.1}\ndestinations:\n  - {name: d, position: [1, 0], "
                          "reward: 5}\n")
    text = run("plan", lone).stdout
    check("1 robot, 1 destination," in text and "0 decision nodes" in text,
          f"plurals: {text!r}")

print(f"{len(failures)} failures")
sys.exit(1 if failures else 0)
