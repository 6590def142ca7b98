// studio overlay for the viser page (injected by the front server).
// Shows the robot's stereo feed (left | right) and turns drags on it (mouse or touch) into neck
// motion: drag right to look right, drag down to look down. The feed comes over WebRTC where the
// browser has it (a video track, as the headset page takes it: web/ui/feed.js, POST
// /api/rtc/watch), else on /ui/ws, one frame at a time: the next is sent only after this page
// acknowledges the last, so latency never builds up. ?transport=ws forces the websocket; two failed
// negotiations in a row fall back to it. The look pad, the shortcuts and the hello stay on /ui/ws
// either way (reliable and in order); while the track is live the socket sends no frames.
(() => {
  "use strict";
  const FEED = window.STUDIO_WIRE.feed; // the feed header's layout (/wire.js, from studio/server/wire.py)
  const RTC_TRIES = 2; // failed WebRTC connections in a row before the websocket keeps the feed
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
  let robot = 0; // the robot of the scene whose feed this page shows (the panel's Drive choice)
  let lastDrawn = -1; // the newest websocket frame drawn (its camera's count)
  // what the tests and benchmarks read: the feed's transport, frames drawn, bytes received (websocket)
  const feedState = window.studioFeed = { transport: null, drawn: 0, rxBytes: 0, rtc: null, rtcFailures: 0, rtcSessions: 0 };

  function send(obj) {
    if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(obj));
  }
  function via() { return feedState.rtc && feedState.rtc.channel ? "webrtc" : "websocket"; }
  function showState() {
    stateEl.textContent = ws && ws.readyState === WebSocket.OPEN ? `live (${via()})` : "reconnecting";
  }

  // the rate line: frames drawn over the last second, counted from the first frame drawn (not
  // from the page's load, which a connection that takes seconds would make read 0.1 fps), and
  // written every second whether frames come or not (a stalled feed reads 0.0, not its old rate)
  let frames = 0, since = null;
  function counted() {
    feedState.drawn += 1;
    if (since === null) since = performance.now(); // the first frame starts the count
    else frames += 1;
  }
  setInterval(() => {
    if (since === null) return;
    const now = performance.now();
    statsEl.textContent = `${((frames * 1000) / (now - since)).toFixed(1)} fps`;
    frames = 0;
    since = now;
  }, 1000);
  function fit(w, h) {
    if (canvas.width !== w || canvas.height !== h) {
      canvas.width = w;
      canvas.height = h;
    }
  }

  // ---- WebRTC: the video track, drawn once per new frame ---------------------------------------
  function connectRtc() {
    if (!StudioFeed.wanted(feedState.rtcFailures, RTC_TRIES)) return;
    const feed = feedState.rtc = new StudioFeed.Feed("/api/rtc/watch", () => {}, { robot });
    feed.open().then(() => {
      if (feedState.rtc !== feed) return feed.close(); // dropped while it negotiated (another robot chosen)
      feedState.rtcFailures = 0;
      feedState.rtcSessions += 1;
      feedState.transport = "webrtc";
      send({ type: "feed", via: "webrtc" });
      showState();
      feed.onLost(() => {
        console.warn("studio: the WebRTC feed was lost; the websocket carries it until it is back");
        dropRtc(1000);
      });
    }, (e) => {
      if (feedState.rtc !== feed) return; // dropped while it negotiated: the next one is under way
      feedState.rtcFailures += 1;
      console.warn(`studio: WebRTC failed (${e}); ${feedState.rtcFailures < RTC_TRIES ? "trying again" : "using the websocket"}`);
      dropRtc(500);
    });
  }
  function dropRtc(retryMs) {
    if (feedState.rtc) feedState.rtc.close();
    feedState.rtc = null;
    feedState.transport = "websocket";
    send({ type: "feed", via: "websocket" });
    showState();
    setTimeout(connectRtc, retryMs);
  }
  function drawVideo() {
    const feed = feedState.rtc;
    const f = feed && feed.channel ? feed.take() : null;
    if (f) {
      const t0 = performance.now();
      fit(feed.video.videoWidth, feed.video.videoHeight);
      ctx.drawImage(feed.video, 0, 0);
      StudioFeed.drawn(f.stamp);
      feed.send({ type: "ack", seq: f.seq, proc_ms: performance.now() - t0 });
      counted();
    }
    requestAnimationFrame(drawVideo);
  }
  addEventListener("pagehide", () => { if (feedState.rtc) feedState.rtc.close(); });

  function hello() {
    const el = document.getElementById("studio-client");
    const given = el ? el.dataset.credential || null : null;
    if (given !== credential) {
      credential = given;
      send({ type: "hello", tab, credential });
    }
    const chosen = el ? Number(el.dataset.robot || 0) : 0;
    if (chosen !== robot) { // another robot's eyes: the socket follows on the server, the track is renegotiated
      robot = chosen;
      lastDrawn = -1; // its camera counts its own frames
      if (feedState.rtc) dropRtc(0);
    }
  }
  setInterval(hello, 250);

  // ---- the websocket: control always, the feed unless the track is live ------------------------
  function connect() {
    const proto = location.protocol === "https:" ? "wss" : "ws";
    ws = new WebSocket(`${proto}://${location.host}/ui/ws`);
    ws.binaryType = "arraybuffer";
    ws.onopen = () => {
      credential = undefined; // force a hello on the new socket
      lastDrawn = -1; // a new server counts from zero
      hello();
      if (via() === "webrtc") send({ type: "feed", via: "webrtc" });
      else feedState.transport = "websocket";
      showState();
    };
    ws.onclose = () => {
      showState();
      setTimeout(connect, 1000);
    };
    ws.onmessage = (ev) => {
      if (typeof ev.data === "string") return;
      const t0 = performance.now();
      const view = new DataView(ev.data);
      const seq = view.getUint32(FEED.seq, true);
      if (via() === "webrtc") return send({ type: "ack", seq, proc_ms: 0 }); // sent before the switch
      feedState.rxBytes += ev.data.byteLength;
      const capture = view.getFloat64(FEED.capture, true);
      const blob = new Blob([new Uint8Array(ev.data, FEED.size)], { type: "image/jpeg" });
      createImageBitmap(blob).then((bmp) => {
        if (seq < lastDrawn) { // two frames may decode at once: never draw an older one last
          bmp.close();
          send({ type: "ack", seq, proc_ms: performance.now() - t0 });
          return;
        }
        lastDrawn = seq;
        fit(bmp.width, bmp.height);
        ctx.drawImage(bmp, 0, 0);
        bmp.close();
        StudioFeed.drawn(capture);
        send({ type: "ack", seq, proc_ms: performance.now() - t0 });
        counted();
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
    connectRtc();
    requestAnimationFrame(drawVideo);
  }
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", mount);
  else mount();
})();
