// studio overlay for the viser page (injected by the front server).
// Shows the robot's stereo feed (left | right) and turns drags on it (mouse or touch) into neck
// motion: drag right to look right, drag down to look down. Frames arrive on /ui/ws, one at a
// time: the next is sent only after this page acknowledges the last, so latency never builds up.
(() => {
  "use strict";
  const FEED = window.STUDIO_WIRE.feed; // the feed header's layout (/wire.js, from studio/server/wire.py)
  const tab = sessionStorage.getItem("studio-tab") || Math.random().toString(36).slice(2);
  sessionStorage.setItem("studio-tab", tab);

  const panel = document.createElement("div");
  panel.id = "studio-feed";
  panel.innerHTML =
    '<div class="sf-head"><span>Head camera (left | right)</span><span id="sf-state">connecting</span></div>' +
    '<canvas id="sf-canvas" width="640" height="240" aria-label="stereo feed and look pad"></canvas>' +
    '<div class="sf-foot"><span id="sf-stats"></span><span class="sf-hint">drag to look</span></div>';
  const canvas = panel.querySelector("canvas");
  const ctx = canvas.getContext("2d");
  const stateEl = panel.querySelector("#sf-state");
  const statsEl = panel.querySelector("#sf-stats");
  let ws = null;
  let credential = null; // the server's proof that this page is its viser client (from the panel)

  function send(obj) {
    if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(obj));
  }

  function hello() {
    const el = document.getElementById("studio-client");
    const given = el ? el.dataset.credential || null : null;
    if (given !== credential) {
      credential = given;
      send({ type: "hello", tab, credential });
    }
  }
  setInterval(hello, 250);

  let lastDrawn = -1;
  let frames = 0, lastFps = performance.now(); // frames drawn since lastFps, for the rate line
  function connect() {
    const proto = location.protocol === "https:" ? "wss" : "ws";
    ws = new WebSocket(`${proto}://${location.host}/ui/ws`);
    ws.binaryType = "arraybuffer";
    ws.onopen = () => {
      stateEl.textContent = "live";
      credential = undefined; // force a hello on the new socket
      lastDrawn = -1; // a new server counts from zero
      hello();
    };
    ws.onclose = () => {
      stateEl.textContent = "reconnecting";
      setTimeout(connect, 1000);
    };
    ws.onmessage = (ev) => {
      if (typeof ev.data === "string") return;
      const t0 = performance.now();
      const view = new DataView(ev.data);
      const seq = view.getUint32(FEED.seq, true);
      const blob = new Blob([new Uint8Array(ev.data, FEED.size)], { type: "image/jpeg" });
      createImageBitmap(blob).then((bmp) => {
        if (seq < lastDrawn) { // two frames may decode at once: never draw an older one last
          bmp.close();
          send({ type: "ack", seq, proc_ms: performance.now() - t0 });
          return;
        }
        lastDrawn = seq;
        if (canvas.width !== bmp.width || canvas.height !== bmp.height) {
          canvas.width = bmp.width;
          canvas.height = bmp.height;
        }
        ctx.drawImage(bmp, 0, 0);
        bmp.close();
        send({ type: "ack", seq, proc_ms: performance.now() - t0 });
        frames += 1;
        const now = performance.now();
        if (now - lastFps > 1000) {
          const fps = (frames * 1000) / (now - lastFps);
          frames = 0;
          lastFps = now;
          statsEl.textContent = `${fps.toFixed(1)} fps`;
        }
      }, () => {
        send({ type: "ack", seq, proc_ms: performance.now() - t0 });
      });
    };
  }

  // drag-to-look, mouse and touch alike (pointer events)
  let dragging = null, acc = [0, 0], scheduled = false;
  function flush() {
    scheduled = false;
    if (acc[0] !== 0 || acc[1] !== 0) {
      // scale by the canvas' on-screen size so a drag across the image means the same on any screen
      const k = 640 / Math.max(1, canvas.clientWidth);
      send({ type: "look", dx: acc[0] * k, dy: acc[1] * k });
      acc = [0, 0];
    }
  }
  canvas.addEventListener("pointerdown", (e) => {
    dragging = { id: e.pointerId, x: e.clientX, y: e.clientY };
    canvas.setPointerCapture(e.pointerId);
    canvas.classList.add("dragging");
    e.preventDefault();
  });
  canvas.addEventListener("pointermove", (e) => {
    if (!dragging || e.pointerId !== dragging.id) return;
    acc[0] += e.clientX - dragging.x;
    acc[1] += e.clientY - dragging.y;
    dragging.x = e.clientX;
    dragging.y = e.clientY;
    if (!scheduled) {
      scheduled = true;
      requestAnimationFrame(flush);
    }
    e.preventDefault();
  });
  const end = (e) => {
    if (dragging && e.pointerId === dragging.id) {
      dragging = null;
      canvas.classList.remove("dragging");
      flush();
    }
  };
  canvas.addEventListener("pointerup", end);
  canvas.addEventListener("pointercancel", end);
  canvas.addEventListener("dblclick", () => send({ type: "look_reset" }));

  // Recording shortcuts (not while typing into a field): R start/stop and save, X discard,
  // N discard and record again.
  const KEYS = { r: "toggle", x: "discard", n: "rerecord" };
  document.addEventListener("keydown", (e) => {
    const t = e.target;
    if (e.repeat || e.ctrlKey || e.metaKey || e.altKey) return;
    if (t && (t.tagName === "INPUT" || t.tagName === "TEXTAREA" || t.isContentEditable)) return;
    const cmd = KEYS[e.key.toLowerCase()];
    if (cmd) { send({ type: "record", cmd }); e.preventDefault(); }
  });

  function mount() {
    document.body.appendChild(panel);
    connect();
  }
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", mount);
  else mount();
})();
