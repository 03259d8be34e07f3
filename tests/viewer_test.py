#!/usr/bin/env python3
"""hedge view in a real browser (issue 21): headless Chromium driven by Selenium.

Opens the page hedge view writes, selects branches by clicking the tree and by the branch's
choices, and checks what the page shows against the plan's JSON (positions, probabilities, the
expected reward given a knowledge state from the outcomes' contributions), that the time slider
moves the robots where the model puts them, and that the page logs no error. Also loads a
1,024-checkpoint two-robot plan and a 6-robot plan and prints how long the page takes (measured,
not asserted). Exits 77 (ctest SKIP_RETURN_CODE) only when Chromium cannot start.

Usage: viewer_test.py HEDGE SCENARIO_DIR WORK_DIR [--screenshot PNG]
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import time

SKIP = 77
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)


def close(a, b, tol=1e-9):
    return abs(a - b) <= tol * max(1.0, abs(b))


def make_plan(hedge, scenario, work, name):
    plan = os.path.join(work, name + ".json")
    page = os.path.join(work, name + ".html")
    with open(plan, "w") as out:
        subprocess.run([hedge, "plan", scenario, "--json"], stdout=out, check=True)
    subprocess.run([hedge, "view", plan, "-o", page], check=True, stdout=subprocess.DEVNULL)
    with open(plan) as f:
        return json.load(f), page


def start_browser():
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError as e:
        print("SKIP: python3-selenium is not installed:", e)
        sys.exit(SKIP)
    options = webdriver.ChromeOptions()
    # HEDGE_CHROMIUM names another binary (a missing one shows the skip).
    options.binary_location = os.environ.get("HEDGE_CHROMIUM", "/usr/bin/chromium")
    for flag in ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--window-size=1400,900",
                 "--user-data-dir=" + tempfile.mkdtemp(prefix="hedge-chromium-")]:
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    try:
        return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    except Exception as e:  # no binary, no driver, no display libraries: cannot test here
        print("SKIP: Chromium cannot start:", str(e).splitlines()[0] if str(e) else repr(e))
        sys.exit(SKIP)


def page_errors(driver):
    return [e for e in driver.get_log("browser") if e.get("level") == "SEVERE"]


def shown(driver):
    """What the page shows for the selected knowledge state."""
    from selenium.webdriver.common.by import By
    out = {
        "probability": float(driver.find_element(By.ID, "probability").get_attribute("data-value")),
        "probability_text": driver.find_element(By.ID, "probability").text,
        "value": float(driver.find_element(By.ID, "value").get_attribute("data-value")),
        "positions": {}, "dots": {},
    }
    for td in driver.find_elements(By.CSS_SELECTOR, "#robots td.pos"):
        robot = td.find_element(By.XPATH, "..").get_attribute("data-robot")
        out["positions"][robot] = (float(td.get_attribute("data-x")), float(td.get_attribute("data-y")))
    for dot in driver.find_elements(By.CSS_SELECTOR, "circle.position"):
        out["dots"][dot.get_attribute("data-robot")] = (float(dot.get_attribute("data-x")),
                                                        float(dot.get_attribute("data-y")))
    return out


def movers(driver):
    from selenium.webdriver.common.by import By
    out = {}
    for g in driver.find_elements(By.CSS_SELECTOR, "g.mover"):
        if g.get_attribute("visibility") == "hidden":
            continue
        out[g.get_attribute("data-robot")] = (float(g.get_attribute("data-x")),
                                              float(g.get_attribute("data-y")))
    return out


def expected_value(plan, node_id):
    """Expected reward given a knowledge state, from the JSON alone: the outcomes' and finish
    orders' contributions in its subtree over its probability, plus what robots finished there
    have earned (their finish route's reward)."""
    nodes = plan["nodes"]
    kids = {}
    for n in nodes:
        kids.setdefault(n["parent"], []).append(n["id"])
    contrib = {}
    for o in plan["outcomes"] + plan["finishes"]:
        contrib[o["node"]] = contrib.get(o["node"], 0.0) + o["contribution"]
    total, stack = 0.0, [node_id]
    while stack:
        a = stack.pop()
        total += contrib.get(a, 0.0)
        stack.extend(kids.get(a, []))
    earned = 0.0
    node = nodes[node_id]
    for robot in node["finished"]:
        a = node["parent"]
        while a is not None:
            if robot in nodes[a].get("finishing", {}):
                f = next(o for o in plan["finishes"] if o["node"] == a)
                earned += next(r["reward"] for r in f["routes"] if r["robot"] == robot)
                break
            a = nodes[a]["parent"]
    return earned + total / node["probability"]


def check_state(driver, plan, node_id, what):
    node = plan["nodes"][node_id]
    s = shown(driver)
    check(close(s["probability"], node["probability"]),
          f"{what}: probability {s['probability']} != {node['probability']}")
    check(close(float(s["probability_text"]), node["probability"], 1e-5),
          f"{what}: probability text {s['probability_text']} != {node['probability']}")
    check(close(s["value"], expected_value(plan, node_id), 1e-9),
          f"{what}: expected reward {s['value']} != {expected_value(plan, node_id)}")
    for where in ("positions", "dots"):
        check(set(s[where]) == set(node["positions"]),
              f"{what}: {where} of {sorted(s[where])}, plan has {sorted(node['positions'])}")
        for robot, p in node["positions"].items():
            q = s[where].get(robot)
            check(q is not None and close(q[0], p[0]) and close(q[1], p[1]),
                  f"{what}: {robot} shown at {q}, plan says {p}")


def click_tree_node(driver, node_id):
    """Scrolls the (virtual) tree list from the top, a page at a time, as a user would, until the
    node's row exists, brings it to the middle and clicks it. The list redraws its rows on every
    scroll, so a row found may be replaced before the click: then it is found again."""
    from selenium.common.exceptions import StaleElementReferenceException
    from selenium.webdriver.common.by import By
    selector = f'#tree .row[data-node="{node_id}"]'
    driver.execute_script("document.getElementById('tree').scrollTop = 0")
    for _ in range(10000):
        # In one script, so no redraw comes between finding the row and scrolling to it.
        found = driver.execute_script(
            "const r = document.querySelector(arguments[0]);"
            "if (r) r.scrollIntoView({block: 'center'}); return !!r", selector)
        if found:
            for _ in range(20):
                time.sleep(0.1)  # the scroll event's redraw
                try:
                    driver.find_element(By.CSS_SELECTOR, selector).click()
                    return
                except StaleElementReferenceException:
                    continue
            break
        moved = driver.execute_script(
            "const t = document.getElementById('tree'); const before = t.scrollTop;"
            "t.scrollTop += t.clientHeight * 0.8; t.dispatchEvent(new Event('scroll'));"
            "return t.scrollTop !== before")
        if not moved:
            break
    raise AssertionError(f"no row for node {node_id} in the tree list")


def run_thesis(driver, hedge, scenarios, work, screenshot):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import Select
    plan, page = make_plan(hedge, os.path.join(scenarios, "thesis_exp1.yaml"), work, "exp1")
    driver.get("file://" + page)
    nodes = plan["nodes"]
    # The root: certain, worth the plan's expected reward.
    check_state(driver, plan, 0, "root")
    check(close(shown(driver)["value"], plan["expected_reward"]),
          "root: expected reward is not the plan's")
    # Click the state in which r1 is dead and r2 alive (a lone survivor).
    lone = next(n["id"] for n in nodes if n["dead"] == ["r1"] and n["alive"] == ["r2"])
    click_tree_node(driver, lone)
    check_state(driver, plan, lone, "clicked r1-dead node")
    # The branch's choice for r1 at checkpoint 1: alive again, the both-alive state.
    select = Select(driver.find_element(By.CSS_SELECTOR,
                                        '#branch select[data-robot="r1"][data-checkpoint="1"]'))
    select.select_by_value("alive")
    both = next(n["id"] for n in nodes if n["checkpoint"] == 1 and n["alive"] == ["r1", "r2"])
    check(driver.execute_script("return hedgeViewer.selected()") == both,
          "choosing r1 alive at checkpoint 1 did not select the both-alive state")
    check_state(driver, plan, both, "r1 alive by the branch's choice")

    # The time slider on the both-alive branch: the starts at 0, the model's straight line to
    # the waypoints at tau_1, then each route to its destination by its arrival.
    slider = driver.find_element(By.ID, "time")
    slider.send_keys(Keys.HOME)
    starts = {r["name"]: r["start"] for r in plan["input"]["robots"]}
    at0 = movers(driver)
    for robot, p in starts.items():
        q = at0.get(robot)
        check(q is not None and close(q[0], p[0]) and close(q[1], p[1]),
              f"slider at 0: {robot} at {q}, start {p}")
    for _ in range(2):
        slider.send_keys(Keys.PAGE_UP)
    t = float(driver.find_element(By.ID, "timeText").get_attribute("data-time"))
    tau1 = plan["input"]["checkpoints"][0]
    check(0 < t < tau1, f"two page-ups moved the slider to t = {t}, not into (0, {tau1})")
    mid = movers(driver)
    for robot, p in starts.items():
        w = nodes[0]["waypoints"][robot]
        want = (p[0] + (w[0] - p[0]) * t / tau1, p[1] + (w[1] - p[1]) * t / tau1)
        q = mid.get(robot)
        check(q is not None and close(q[0], want[0], 1e-6) and close(q[1], want[1], 1e-6),
              f"slider at t = {t}: {robot} at {q}, the straight line gives {want}")
    slider.send_keys(Keys.END)
    end = movers(driver)
    outcome = next(o for o in plan["outcomes"] if o["node"] == both)
    destinations = {d["name"]: d["position"] for d in plan["input"]["destinations"]}
    for route in outcome["routes"]:
        d = destinations[route["destination"]]
        q = end.get(route["robot"])
        check(q is not None and close(q[0], d[0], 1e-6) and close(q[1], d[1], 1e-6),
              f"slider at the end: {route['robot']} at {q}, its route ends at {d}")
    t_end = float(driver.find_element(By.ID, "timeText").get_attribute("data-time"))
    check(close(t_end, max(r["arrival"] for r in outcome["routes"])),
          f"the slider ends at {t_end}, not at the last arrival")
    # Back to the root by clicking it, for the README's screenshot mid-way.
    click_tree_node(driver, 0)
    check_state(driver, plan, 0, "root clicked again")
    slider.send_keys(Keys.HOME)
    for _ in range(3):
        slider.send_keys(Keys.PAGE_UP)
    if screenshot:
        driver.save_screenshot(screenshot)
        print("screenshot:", screenshot)
    errors = page_errors(driver)
    check(not errors, f"the page logged errors: {errors}")


def run_early_finish(driver, hedge, scenarios, work):
    """Finish orders: a state reached after a robot reported its finish."""
    plan, page = make_plan(hedge, os.path.join(scenarios, "early_finish.yaml"), work, "early")
    driver.get("file://" + page)
    check_state(driver, plan, 0, "early_finish root")
    check(close(shown(driver)["value"], plan["expected_reward"]),
          "early_finish root: expected reward is not the plan's")
    finished = [n["id"] for n in plan["nodes"] if n["finished"]]
    check(len(finished) > 0, "early_finish has no state with a finished robot")
    if finished:
        driver.execute_script(f"hedgeViewer.select({plan['nodes'][finished[0]]['parent']})")
        click_tree_node(driver, finished[0])
        check_state(driver, plan, finished[0], "early_finish finished state")
    errors = page_errors(driver)
    check(not errors, f"early_finish page logged errors: {errors}")


def write_big_scenarios(work):
    ck = ", ".join(f"{10.0 * (i + 1) / 1024:.6f}" for i in range(1024))
    k1024 = os.path.join(work, "k1024.yaml")
    with open(k1024, "w") as f:
        f.write(f"""name: two-robots-k1024
checkpoints: [{ck}]
robots:
  - {{name: r1, start: [0.0, 10.0], survival: {{probability: 0.5, time: 5.0}}}}
  - {{name: r2, start: [10.0, 10.0], survival: {{probability: 0.5, time: 5.0}}}}
destinations:
  - {{name: d1, position: [-10.0, 0.0], reward: 10.0}}
  - {{name: d2, position: [10.0, 0.0], reward: 15.0}}
""")
    six = os.path.join(work, "six.yaml")
    robots = "\n".join(
        f"  - {{name: r{i + 1}, start: [{-15 + 6 * i}.0, 12.0], "
        f"survival: {{probability: {p}, time: 6.0}}}}"
        for i, p in enumerate([0.6, 0.8, 0.5, 0.9, 0.7, 0.75]))
    dests = "\n".join(f"  - {{name: d{i + 1}, position: [{-15 + 6 * i}.0, 0.0], reward: {m}}}"
                      for i, m in enumerate([8, 18, 14, 10, 12, 16]))
    with open(six, "w") as f:
        f.write(f"name: six-robots\ncheckpoints: [2.0, 4.0]\nrobots:\n{robots}\n"
                f"destinations:\n{dests}\n")
    return k1024, six


def run_big(driver, hedge, work):
    """Large trees stay usable: the deepest state is reached by clicks, its numbers are the
    plan's; the load and selection times are printed (docs/figures.md, "Viewer")."""
    from selenium.webdriver.common.by import By
    for scenario in write_big_scenarios(work):
        name = os.path.splitext(os.path.basename(scenario))[0]
        plan, page = make_plan(hedge, scenario, work, name)
        driver.get("file://" + page)
        init = driver.execute_script("return hedgeViewer.initMs")
        rows = len(driver.find_elements(By.CSS_SELECTOR, "#tree .row"))
        check(rows < 200, f"{name}: {rows} tree rows in the page (the list should be virtual)")
        # The least probable leaf: selected by clicking its row once its parent is open.
        nodes = plan["nodes"]
        leaf = min((n for n in nodes if n["parent"] is not None and n["kind"] != "decision"),
                   key=lambda n: (n["probability"], -n["checkpoint"]))
        driver.execute_script(f"hedgeViewer.select({leaf['parent']})")
        click_tree_node(driver, leaf["id"])
        select_ms = driver.execute_script("return hedgeViewer.lastSelectMs")
        check_state(driver, plan, leaf["id"], f"{name} leaf {leaf['id']}")
        errors = page_errors(driver)
        check(not errors, f"{name}: the page logged errors: {errors}")
        print(f"{name}: {len(nodes)} knowledge states, page {os.path.getsize(page)} bytes, "
              f"load {init:.0f} ms, select {select_ms:.0f} ms, {rows} tree rows in the DOM")


def main():
    args = sys.argv[1:]
    screenshot = None
    if "--screenshot" in args:
        k = args.index("--screenshot")
        screenshot = args[k + 1]
        del args[k:k + 2]
    hedge, scenarios, work = args
    os.makedirs(work, exist_ok=True)
    driver = start_browser()
    try:
        run_thesis(driver, hedge, scenarios, work, screenshot)
        run_early_finish(driver, hedge, scenarios, work)
        run_big(driver, hedge, work)
    finally:
        driver.quit()
    print(f"viewer_test: {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
