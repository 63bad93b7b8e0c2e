#!/usr/bin/python3
"""Drive headless Chromium over its DevTools protocol for the display test.

    display_browser.py URL TMPDIR

Starts Chromium (own --user-data-dir in TMPDIR, loopback only: every other
host resolves to nothing and goes to a dead proxy), opens URL, then answers
JSON commands, one a line on stdin, with one JSON line on stdout:
  {"cmd": "expect", "bodies": {NAME: "ok"|"NO DATA"}, "helis": {ID: LABEL},
   "changed_from": {ID: POSITION_TEXT}, "timeout": S}
      waits until the page's tables (what a person reads) show that, and the
      banner is hidden ("banner": true: shown); answers {"ok": bool, "view": ...}
  {"cmd": "screenshot", "path": FILE}      a PNG of the page
  {"cmd": "quit"}
Exit 77 when Chromium or the websocket module is missing.
"""
import base64
import json
import os
import subprocess
import sys
import time
import urllib.request

try:
    import websocket  # Debian python3-websocket
except ImportError:
    print("SKIP: python3-websocket is not installed", file=sys.stderr)
    sys.exit(77)

CHROMIUM = os.environ.get("FP_CHROMIUM", "chromium")

# What a person sees: the text of the table rows and whether the banner shows.
VIEW_JS = r"""
(() => {
  const rows = (id, key) => Array.from(document.querySelectorAll('#' + id + ' tbody tr')).map(
      (tr) => ({ key: tr.dataset[key], cells: Array.from(tr.cells).map((c) => c.innerText) }));
  const nd = document.getElementById('nodata');
  return JSON.stringify({ bodies: rows('bodies', 'body'), helis: rows('helis', 'heli'),
                          nodes: rows('nodes', 'node'),
                          banner: !nd.hidden && nd.offsetParent !== null,
                          banner_text: nd.innerText, status: document.getElementById('status').innerText });
})()
"""


class Page:
    def __init__(self, url, tmp):
        self.tmp = tmp
        prof = os.path.join(tmp, "chromium-profile")
        os.makedirs(prof, exist_ok=True)
        args = [CHROMIUM, "--headless=new", "--disable-gpu", "--no-first-run",
                "--no-default-browser-check", "--disable-extensions",
                "--disable-background-networking", "--disable-component-update",
                "--disable-sync", "--disable-default-apps", "--no-pings",
                "--disable-domain-reliability", "--metrics-recording-only",
                "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
                "--proxy-server=127.0.0.1:9", "--user-data-dir=" + prof,
                "--remote-debugging-address=127.0.0.1", "--remote-debugging-port=0",
                "--window-size=1500,1500", "about:blank"]
        if os.geteuid() == 0:
            args.insert(1, "--no-sandbox")
        try:
            self.proc = subprocess.Popen(args, stdout=subprocess.DEVNULL,
                                         stderr=open(os.path.join(tmp, "chromium.log"), "w"))
        except FileNotFoundError:
            print("SKIP: chromium is not installed", file=sys.stderr)
            sys.exit(77)
        port_file = os.path.join(prof, "DevToolsActivePort")
        t0 = time.time()
        while not os.path.exists(port_file) or os.path.getsize(port_file) == 0:
            if time.time() - t0 > 30 or self.proc.poll() is not None:
                raise RuntimeError("chromium did not open its DevTools port")
            time.sleep(0.1)
        port = int(open(port_file).read().split()[0])
        targets = json.load(urllib.request.urlopen("http://127.0.0.1:%d/json/list" % port))
        page = [t for t in targets if t["type"] == "page"][0]
        self.ws = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=30,
                                              suppress_origin=True)
        self.id = 0
        self.call("Page.enable")
        self.call("Page.navigate", url=url)

    def call(self, method, **params):
        self.id += 1
        self.ws.send(json.dumps({"id": self.id, "method": method, "params": params}))
        while True:
            m = json.loads(self.ws.recv())
            if m.get("id") == self.id:
                if "error" in m:
                    raise RuntimeError("%s: %s" % (method, m["error"]))
                return m["result"]

    def view(self):
        r = self.call("Runtime.evaluate", expression=VIEW_JS, returnByValue=True)
        v = r.get("result", {}).get("value")
        return json.loads(v) if isinstance(v, str) else None

    def close(self):
        try:
            self.ws.close()
        finally:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()


def matches(v, want):
    if v is None:
        return False
    bodies = {r["key"]: r["cells"] for r in v["bodies"]}
    helis = {r["key"]: r["cells"] for r in v["helis"]}
    for name, state in want.get("bodies", {}).items():
        cells = bodies.get(name)
        if not cells or len(cells) < 2:
            return False
        shown = "NO DATA" if cells[1] == "NO DATA" else ("ok" if cells[1].startswith("ok") else cells[1])
        if shown != state:
            return False
    for hid, label in want.get("helis", {}).items():
        cells = helis.get(hid)
        if not cells or cells[1] != label:
            return False
    for hid, pos in want.get("changed_from", {}).items():
        cells = helis.get(hid)
        if not cells or cells[2] == pos:
            return False
    if v["banner"] != want.get("banner", False):
        return False
    return True


def main():
    url, tmp = sys.argv[1], sys.argv[2]
    page = Page(url, tmp)
    try:
        for line in sys.stdin:
            cmd = json.loads(line)
            if cmd["cmd"] == "quit":
                break
            if cmd["cmd"] == "expect":
                t0, v = time.time(), None
                while time.time() - t0 < cmd.get("timeout", 30):
                    v = page.view()
                    if matches(v, cmd):
                        break
                    time.sleep(0.25)
                reply = {"ok": matches(v, cmd), "view": v, "waited_s": round(time.time() - t0, 2)}
            elif cmd["cmd"] == "screenshot":
                r = page.call("Page.captureScreenshot", format="png", captureBeyondViewport=True)
                with open(cmd["path"], "wb") as f:
                    f.write(base64.b64decode(r["data"]))
                reply = {"ok": True, "path": cmd["path"]}
            else:
                reply = {"ok": False, "error": "unknown command"}
            print(json.dumps(reply), flush=True)
    finally:
        page.close()


if __name__ == "__main__":
    main()
