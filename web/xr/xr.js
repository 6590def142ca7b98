// studio headset page: WebXR (immersive-vr) with hand tracking; poses out, stereo frames in.
// Plain WebGL2, no build step. Each eye draws one head-locked quad with its half of the newest
// frame (left | right); one texture is reused.
// Two transports: WebRTC (the feed as a video track, poses and acknowledgements on an unordered
// data channel without retransmission; studio/server/rtc.py, negotiated by web/ui/feed.js, which
// the laptop UI's feed panel shares) where the browser has it, else the
// websocket /xr/ws (JPEG frames, only the newest decoded, each drawn frame acknowledged and the
// next sent only then). ?transport=ws forces the websocket; a failed negotiation falls back to it.
const WIRE = window.STUDIO_WIRE; // the server's formats (/wire.js, from studio/server/wire.py)
const SCHEMA = WIRE.schema, FEED = WIRE.feed, POSE = WIRE.pose, JOINTS = WIRE.joints;
const QUAD_DISTANCE = 1.5; // metres in front of each eye
const ENGAGE_PINCH = 0.025, ENGAGE_HOLD_MS = 600; // both hands pinched this close, this long
const HUD_W = 1024, HUD_H = 160; // the status strip under the feed (canvas pixels)
const RTC_TRIES = 2; // failed WebRTC connections in a row before the websocket takes over

const enterBtn = document.getElementById("enter");
const statusEl = document.getElementById("status");
const canvas = document.getElementById("gl");
const gl = canvas.getContext("webgl2", { xrCompatible: true, antialias: false });

const state = window.studioXR = { engaged: false, pinchSince: null, toggled: false, ws: null, seq: 0, sentAt: new Map(), poseHz: 0, frameHz: 0, controls: false,
  controller: null, held: [], frames: 0, poses: 0, lastRate: performance.now(), pendingFrame: null, decoding: false,
  recording: null, latencyMs: null, hudText: "", previewed: 0,
  transport: null, channel: null, pc: null, rtc: null, rtcFailures: 0, decoded: 0, drawn: 0, rxBytes: 0, posesHeld: 0 };

// ---- transports ------------------------------------------------------------------------------
function onStatus(m) {
  if (m.type === "status") Object.assign(state, { controls: m.controls, controller: m.controller, held: m.held, recording: m.recording || null, fov: m.fov }), updateHud();
}
// which robot of the scene this headset drives (?robot=K on the page's address; the first by default)
const ROBOT = new URLSearchParams(location.search).get("robot");
function rtcWanted() { return StudioFeed.wanted(state.rtcFailures, RTC_TRIES); }
function connect() {
  if (!rtcWanted()) return connectWs();
  connectRtc().catch((e) => {
    console.warn(`studio: WebRTC failed (${e}); ${state.rtcFailures + 1 < RTC_TRIES ? "trying again" : "using the websocket"}`);
    dropRtc();
    state.rtcFailures += 1;
    setTimeout(connect, 500);
  });
}
function connectWs() {
  const proto = location.protocol === "https:" ? "wss" : "ws";
  const ws = new WebSocket(`${proto}://${location.host}/xr/ws${ROBOT === null ? "" : `?robot=${encodeURIComponent(ROBOT)}`}`);
  ws.binaryType = "arraybuffer";
  ws.onmessage = (ev) => {
    if (typeof ev.data === "string") return onStatus(JSON.parse(ev.data));
    state.rxBytes += ev.data.byteLength;
    state.pendingFrame = ev.data; // keep only the newest
    decodeNewest();
  };
  ws.onclose = () => { state.ws = null; setTimeout(connect, 1000); };
  ws.onopen = () => { state.ws = ws; state.transport = "websocket"; };
}
async function connectRtc() {
  const extra = ROBOT === null ? {} : { robot: ROBOT };
  const feed = state.rtc = new StudioFeed.Feed("/api/rtc/offer", onStatus, extra); // the shared part: web/ui/feed.js
  await feed.open();
  Object.assign(state, { channel: feed.channel, pc: feed.pc, transport: "webrtc", rtcFailures: 0 });
  feed.onLost(() => { if (state.rtc === feed) { dropRtc(); setTimeout(connect, 1000); } });
}
function dropRtc() {
  if (state.rtc) state.rtc.close();
  Object.assign(state, { rtc: null, pc: null, channel: null, transport: null });
}
// a reload or a closed tab says goodbye (the peer's channel closes at once on the server)
addEventListener("pagehide", () => { if (state.rtc) state.rtc.close(); });
function connected() { return state.ws !== null || state.channel !== null; }
function send(obj) {
  if (state.rtc && state.channel && state.channel.readyState === "open") state.rtc.send(obj);
  else if (state.ws && state.ws.readyState === WebSocket.OPEN) state.ws.send(JSON.stringify(obj));
}
function sendBytes(buf) {
  if (state.channel && state.channel.readyState === "open") state.channel.send(buf);
  else if (state.ws && state.ws.readyState === WebSocket.OPEN) state.ws.send(buf);
}

// ---- the video track -------------------------------------------------------------------------
// Each frame the video decoded is uploaded once, when the page next draws (an XR frame, or the
// preview outside VR), and acknowledged; the track needs no pacing from here.
function uploadVideo() {
  const feed = state.rtc;
  const f = feed && feed.take();
  if (!f) return false;
  state.decoded = feed.shown;
  const t0 = performance.now();
  gl.bindTexture(gl.TEXTURE_2D, tex);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, gl.RGBA, gl.UNSIGNED_BYTE, feed.video);
  texReady = true;
  texInfo = { w: feed.video.videoWidth / 2, h: feed.video.videoHeight };
  state.frames += 1;
  state.drawn += 1;
  StudioFeed.drawn(f.stamp);
  const ack = { v: SCHEMA, type: "ack", seq: f.seq, proc_ms: performance.now() - t0 };
  const sent = state.sentAt.get(f.marker);
  if (sent !== undefined) ack.pose_to_photon_ms = state.latencyMs = performance.now() - sent;
  send(ack);
  return true;
}
function previewVideo() {
  if (uploadVideo()) drawPreview();
  requestAnimationFrame(previewVideo);
}

// ---- frames ----------------------------------------------------------------------------------
let tex = null, texReady = false, texInfo = { w: 1, h: 1 };
function decodeNewest() {
  if (state.decoding || !state.pendingFrame) return;
  const buf = state.pendingFrame;
  state.pendingFrame = null;
  state.decoding = true;
  const t0 = performance.now();
  const view = new DataView(buf);
  const seq = view.getUint32(FEED.seq, true), eyeW = view.getUint16(FEED.width, true), eyeH = view.getUint16(FEED.height, true);
  const poseSeq = view.getInt32(FEED.pose_seq, true), capture = view.getFloat64(FEED.capture, true);
  createImageBitmap(new Blob([new Uint8Array(buf, FEED.size)], { type: "image/jpeg" })).then((bmp) => {
    gl.bindTexture(gl.TEXTURE_2D, tex);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, gl.RGBA, gl.UNSIGNED_BYTE, bmp);
    bmp.close();
    texReady = true;
    texInfo = { w: eyeW, h: eyeH };
    drawPreview();
    state.decoding = false;
    state.frames += 1;
    state.drawn += 1;
    StudioFeed.drawn(capture);
    const sent = state.sentAt.get(poseSeq);
    const ack = { v: SCHEMA, type: "ack", seq, proc_ms: performance.now() - t0 };
    if (sent !== undefined) ack.pose_to_photon_ms = state.latencyMs = performance.now() - sent;
    send(ack);
    decodeNewest();
  }, () => { state.decoding = false; send({ v: SCHEMA, type: "ack", seq, proc_ms: 0 }); });
}

// ---- drawing ---------------------------------------------------------------------------------
let prog = null, vao = null, uMvp = null, uHalf = null;
function setupGL() {
  const vs = `#version 300 es
  in vec2 pos; uniform mat4 mvp; uniform vec2 eyeU; out vec2 uv;
  void main() { uv = vec2(eyeU.x + (pos.x * 0.5 + 0.5) * 0.5, 0.5 - pos.y * 0.5);
    gl_Position = mvp * vec4(pos.x * eyeU.y, pos.y, 0.0, 1.0); }`;
  const fs = `#version 300 es
  precision mediump float; in vec2 uv; uniform sampler2D img; out vec4 color;
  void main() { color = texture(img, uv); }`;
  prog = link(vs, fs);
  uMvp = gl.getUniformLocation(prog, "mvp");
  uHalf = gl.getUniformLocation(prog, "eyeU");
  vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  const vbo = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, vbo);
  gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 1, -1, -1, 1, 1, 1]), gl.STATIC_DRAW);
  const loc = gl.getAttribLocation(prog, "pos");
  gl.enableVertexAttribArray(loc);
  gl.vertexAttribPointer(loc, 2, gl.FLOAT, false, 0, 0);
  tex = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, tex);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
}

// ---- status strip (in VR) ---------------------------------------------------------------------
// A 2-D canvas with the status text, uploaded to its own texture when the text changes and drawn
// head-locked under the feed in each eye.
const hud = { canvas: document.createElement("canvas"), tex: null, prog: null, uMvp: null, text: null };
hud.canvas.width = HUD_W; hud.canvas.height = HUD_H;
function setupHud() {
  const vs = `#version 300 es
  in vec2 pos; uniform mat4 mvp; out vec2 uv;
  void main() { uv = vec2(pos.x * 0.5 + 0.5, 0.5 - pos.y * 0.5); gl_Position = mvp * vec4(pos, 0.0, 1.0); }`;
  const fs = `#version 300 es
  precision mediump float; in vec2 uv; uniform sampler2D img; out vec4 color;
  void main() { color = texture(img, uv); }`;
  hud.prog = link(vs, fs);
  hud.uMvp = gl.getUniformLocation(hud.prog, "mvp");
  hud.tex = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, hud.tex);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
}
function hudLines() {
  const r = state.recording;
  const rec = !r ? "" : r.state === "recording"
    ? `REC ● episode ${r.episodes} · ${r.frames} frames` + (r.gesture > 0 ? ` · ending ${Math.round(r.gesture * 100)}%` : "")
    : `recorder idle · ${r.episodes} episodes saved` + (r.saving ? ` · saving ${r.saving}` : "") + (r.error ? ` · ${r.error}` : "");
  const who = state.controls ? "you control" : (state.controller ? `watching (${state.controller})` : "nobody controls");
  return [
    `${connected() ? `connected (${state.transport})` : "connecting…"} · ${who} · ${state.engaged ? "ENGAGED" : "not engaged: pinch both hands"}`,
    `poses ${state.poseHz.toFixed(0)}/s · frames ${state.frameHz.toFixed(1)}/s · latency ${state.latencyMs === null ? "–" : state.latencyMs.toFixed(0) + " ms"}`,
    rec,
  ];
}
function updateHud() {
  const text = hudLines().join("\n");
  state.hudText = text;
  if (text === hud.text || !hud.tex) return;
  hud.text = text;
  const c = hud.canvas.getContext("2d");
  c.fillStyle = "rgba(16, 18, 22, 0.88)"; c.fillRect(0, 0, HUD_W, HUD_H);
  c.font = "34px system-ui, sans-serif"; c.textBaseline = "top";
  text.split("\n").forEach((line, i) => {
    c.fillStyle = line.startsWith("REC") ? "#ff5a5a" : (i === 0 && state.engaged ? "#7be08a" : "#e8e8e8");
    c.fillText(line, 24, 14 + i * 46);
  });
  gl.bindTexture(gl.TEXTURE_2D, hud.tex);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, gl.RGBA, gl.UNSIGNED_BYTE, hud.canvas);
}
function drawHud(projection) {
  if (!hud.text || !state.fov) return;
  // under the feed, at the same distance, tilted nowhere: a glance down reads it
  const [fh, fw] = quadSize(), w = fw * 0.8;
  const h = w * HUD_H / HUD_W, y = -fh - h - 0.03;
  const model = new Float32Array([w, 0, 0, 0, 0, h, 0, 0, 0, 0, 1, 0, 0, y, -QUAD_DISTANCE, 1]);
  gl.useProgram(hud.prog);
  gl.uniformMatrix4fv(hud.uMvp, false, mul(projection, model));
  gl.bindVertexArray(vao);
  gl.activeTexture(gl.TEXTURE0);
  gl.bindTexture(gl.TEXTURE_2D, hud.tex);
  gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
}

function link(vsSrc, fsSrc) {
  const compile = (type, src) => {
    const sh = gl.createShader(type); gl.shaderSource(sh, src); gl.compileShader(sh);
    if (!gl.getShaderParameter(sh, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(sh));
    return sh;
  };
  const p = gl.createProgram();
  gl.attachShader(p, compile(gl.VERTEX_SHADER, vsSrc));
  gl.attachShader(p, compile(gl.FRAGMENT_SHADER, fsSrc));
  gl.bindAttribLocation(p, 0, "pos");
  gl.linkProgram(p);
  return p;
}

function mul(a, b) { // column-major 4x4
  const o = new Float32Array(16);
  for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) {
    let s = 0; for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k]; o[c * 4 + r] = s;
  }
  return o;
}

// Half height and half width (m) of a quad QUAD_DISTANCE away that fills the robot camera's field
// of view (one eye's image; the server's status says it, for the robot it drives now).
function quadSize() {
  const rad = Math.PI / 180;
  return [QUAD_DISTANCE * Math.tan(state.fov[1] * rad / 2), QUAD_DISTANCE * Math.tan(state.fov[0] * rad / 2)];
}

function drawEye(projection, eyeIndex) {
  if (!texReady || !state.fov) return;
  // a head-locked quad QUAD_DISTANCE in front of the eye, as large as the camera's field of view
  const [h, w] = quadSize();
  const model = new Float32Array([w, 0, 0, 0, 0, h, 0, 0, 0, 0, 1, 0, 0, 0, -QUAD_DISTANCE, 1]);
  drawHalf(mul(projection, model), eyeIndex);
}

// The feed's half for eye `eyeIndex` (0 left, 1 right) on the unit quad, transformed by `mvp`.
function drawHalf(mvp, eyeIndex) {
  gl.useProgram(prog);
  gl.uniformMatrix4fv(uMvp, false, mvp);
  gl.uniform2f(uHalf, eyeIndex === 1 ? 0.5 : 0.0, 1.0);
  gl.bindVertexArray(vao);
  gl.activeTexture(gl.TEXTURE0);
  gl.bindTexture(gl.TEXTURE_2D, tex);
  gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
}

// Outside VR (before entering, on a desktop, after leaving) the page's canvas shows the feed as
// it arrives, left eye | right eye, so the page is seen to be live before the headset goes on.
const IDENTITY = new Float32Array([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
function drawPreview() {
  if (document.body.dataset.xr === "running") return;
  if (canvas.width !== 2 * texInfo.w || canvas.height !== texInfo.h) {
    canvas.width = 2 * texInfo.w;
    canvas.height = texInfo.h;
  }
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  for (const eye of [0, 1]) {
    gl.viewport(eye * texInfo.w, 0, texInfo.w, texInfo.h);
    drawHalf(IDENTITY, eye);
  }
  state.previewed += 1;
}

// ---- poses -----------------------------------------------------------------------------------
const jointBuf = new Float32Array(16 * 25), radiiBuf = new Float32Array(25);
// Poses go binary (poseBytes): as JSON a pose was 17 kB (7 kB with its numbers rounded), 15
// packets on a data channel that never retransmits, each one able to lose it (benchmarks/
// RESULTS.md, the WAN run); as float32s 3.5 kB, three packets, and on a lossy link the channel's
// congestion window let through 7 of them a second. The compact form (studio/server/wire.py,
// POSE_COMPACT_MAGIC) is about 1 kB, one packet: the head and wrists as float32s, every other
// joint as float16s, its offset from the wrist and its rotation (w, x, y, z).
// More than this many bytes still queued on the data channel: the next pose waits for the one
// after (newest only, as the video does); a congested link must not queue poses seconds deep.
const POSE_BACKLOG = 16 * 1024;
function handMessage(frame, source, ref) {
  if (source.hand) {
    const spaces = JOINTS.map((n) => source.hand.get(n));
    const okPoses = frame.fillPoses(spaces, ref, jointBuf);
    const okRadii = frame.fillJointRadii(spaces, radiiBuf);
    if (!okPoses) return { tracked: false, joints: new Array(400).fill(null), radii: null, pinch: null };
    return { tracked: true, joints: Array.from(jointBuf), radii: okRadii ? Array.from(radiiBuf) : null, pinch: null };
  }
  // a controller stands in: grip pose as the wrist (and every joint), trigger as the pinch
  const grip = source.gripSpace && frame.getPose(source.gripSpace, ref);
  if (!grip) return { tracked: false, joints: new Array(400).fill(null), radii: null, pinch: null };
  const m = Array.from(grip.transform.matrix);
  const trigger = source.gamepad && source.gamepad.buttons[0] ? source.gamepad.buttons[0].value : 0;
  return { tracked: true, joints: Array(25).fill(m).flat(), radii: null, pinch: trigger };
}

function pinched(hand) {
  if (!hand || !hand.tracked) return false;
  if (hand.pinch !== null) return hand.pinch > 0.9; // a controller's trigger
  const j = hand.joints, a = 4 * 16 + 12, b = 9 * 16 + 12; // thumb tip, index tip (translation)
  if (j[a] === null || j[b] === null) return false;
  return Math.hypot(j[a] - j[b], j[a + 1] - j[b + 1], j[a + 2] - j[b + 2]) < ENGAGE_PINCH;
}

// Engage and disengage: pinch both hands for ENGAGE_HOLD_MS. The robot follows only while engaged.
function updateEngage(hands, now) {
  if (pinched(hands.left) && pinched(hands.right)) {
    if (state.pinchSince === null) state.pinchSince = now;
    if (!state.toggled && now - state.pinchSince > ENGAGE_HOLD_MS) {
      state.engaged = !state.engaged;
      state.toggled = true;
    }
  } else {
    state.pinchSince = null;
    state.toggled = false;
  }
}

function sendPose(frame, ref, viewer) {
  const hands = { left: null, right: null };
  for (const source of frame.session.inputSources) {
    if (source.handedness === "left" || source.handedness === "right") hands[source.handedness] = handMessage(frame, source, ref);
  }
  updateEngage(hands, performance.now());
  if (state.channel && state.channel.bufferedAmount > POSE_BACKLOG) { state.posesHeld += 1; return; }
  state.seq += 1;
  const t = performance.now();
  state.sentAt.set(state.seq, t);
  if (state.sentAt.size > 240) state.sentAt.delete(state.sentAt.keys().next().value);
  sendBytes(poseBytes(state.seq, t, state.engaged, viewer.transform.matrix, hands));
  state.poses += 1;
}

// The pose in its binary form (studio/server/wire.py, POSE_HEADER; the layout from /wire.js):
// the JSON pose's fields as float32s, half the bytes, so fewer packets a lost one can sink.
// float16 bits of a number (round to nearest; NaN for null, a joint lost; infinity beyond range)
const f32 = new Float32Array(1), u32 = new Uint32Array(f32.buffer);
function half(x) {
  if (x === null || Number.isNaN(x)) return 0x7e00;
  f32[0] = x;
  const b = u32[0], sign = (b >>> 16) & 0x8000, e = ((b >>> 23) & 0xff) - 112, m = b & 0x7fffff;
  if (e >= 31) return sign | 0x7c00; // too large, or infinite
  if (e <= 0) return e < -10 ? sign : sign | ((((m | 0x800000) >>> (1 - e)) + 0x1000) >>> 13); // subnormal
  return (sign | (e << 10) | (m >>> 13)) + ((m >>> 12) & 1); // a carry rounds up into the exponent
}
// the rotation (w, x, y, z) of the column-major 4x4 at j[o..o+15]
function quat(j, o) {
  const r00 = j[o], r10 = j[o + 1], r20 = j[o + 2], r01 = j[o + 4], r11 = j[o + 5], r21 = j[o + 6];
  const r02 = j[o + 8], r12 = j[o + 9], r22 = j[o + 10], tr = r00 + r11 + r22;
  if (tr > 0) { const s = 2 * Math.sqrt(tr + 1); return [s / 4, (r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s]; }
  if (r00 > r11 && r00 > r22) { const s = 2 * Math.sqrt(1 + r00 - r11 - r22); return [(r21 - r12) / s, s / 4, (r01 + r10) / s, (r02 + r20) / s]; }
  if (r11 > r22) { const s = 2 * Math.sqrt(1 + r11 - r00 - r22); return [(r02 - r20) / s, (r01 + r10) / s, s / 4, (r12 + r21) / s]; }
  const s = 2 * Math.sqrt(1 + r22 - r00 - r11);
  return [(r10 - r01) / s, (r02 + r20) / s, (r12 + r21) / s, s / 4];
}
function poseBytes(seq, t, engaged, head, hands) {
  let flags = engaged ? POSE.engaged : 0, size = POSE.at.size + 64;
  const sent = ["left", "right"].map((side, k) => {
    const h = hands[side];
    if (!h) return null;
    const bits = POSE.hands[k];
    flags |= bits.present | (h.tracked ? bits.tracked : 0) | (h.radii ? bits.radii : 0) | (h.pinch !== null ? bits.pinch : 0);
    size += 64 + 2 * 7 * 24 + (h.radii ? 2 * 25 : 0) + (h.pinch !== null ? 4 : 0);
    return h;
  });
  const buf = new ArrayBuffer(size), view = new DataView(buf);
  new Uint8Array(buf, POSE.at.magic, 4).set(Array.from(POSE.compact, (c) => c.charCodeAt(0)));
  view.setUint32(POSE.at.seq, seq >>> 0, true);
  view.setFloat64(POSE.at.t, t, true);
  view.setUint32(POSE.at.flags, flags, true);
  let at = POSE.at.size;
  const f32s = (xs) => { for (const x of xs) { view.setFloat32(at, x === null ? NaN : x, true); at += 4; } };
  const f16s = (xs) => { for (const x of xs) { view.setUint16(at, half(x), true); at += 2; } };
  f32s(head);
  for (const h of sent) {
    if (!h) continue;
    const j = h.joints;
    f32s(j.slice(0, 16)); // the wrist
    const wristKnown = j[12] !== null && j[13] !== null && j[14] !== null;
    const ox = wristKnown ? j[12] : head[12], oy = wristKnown ? j[13] : head[13], oz = wristKnown ? j[14] : head[14];
    for (let k = 1; k < 25; k++) {
      const o = 16 * k;
      if (j.slice(o, o + 16).some((x) => x === null || !Number.isFinite(x))) f16s([null, null, null, null, null, null, null]);
      else f16s([j[o + 12] - ox, j[o + 13] - oy, j[o + 14] - oz, ...quat(j, o)]);
    }
    if (h.radii) f16s(h.radii);
    if (h.pinch !== null) f32s([h.pinch]);
  }
  return buf;
}

// ---- session ---------------------------------------------------------------------------------
async function enter() {
  const session = await navigator.xr.requestSession("immersive-vr", {
    requiredFeatures: ["local-floor"], optionalFeatures: ["hand-tracking"] });
  await gl.makeXRCompatible();
  session.updateRenderState({ baseLayer: new XRWebGLLayer(session, gl) });
  const ref = await session.requestReferenceSpace("local-floor");
  enterBtn.disabled = true;
  enterBtn.textContent = "In VR";
  document.body.dataset.xr = "running";
  session.addEventListener("end", () => { enterBtn.disabled = false; enterBtn.textContent = "Enter VR"; document.body.dataset.xr = "ended"; });
  const onFrame = (time, frame) => {
    session.requestAnimationFrame(onFrame);
    const viewer = frame.getViewerPose(ref);
    const layer = session.renderState.baseLayer;
    gl.bindFramebuffer(gl.FRAMEBUFFER, layer.framebuffer);
    gl.clearColor(0.05, 0.05, 0.06, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    if (!viewer) return;
    sendPose(frame, ref, viewer);
    uploadVideo();
    viewer.views.forEach((view) => {
      const vp = layer.getViewport(view);
      gl.viewport(vp.x, vp.y, vp.width, vp.height);
      drawEye(view.projectionMatrix, view.eye === "right" ? 1 : 0);
      drawHud(view.projectionMatrix);
    });
  };
  session.requestAnimationFrame(onFrame);
}

function showStatus() {
  send({ v: SCHEMA, type: "ping" }); // a WebRTC peer not heard from is dropped: a closed tab says nothing
  const now = performance.now(), dt = (now - state.lastRate) / 1000;
  state.poseHz = state.poses / dt; state.frameHz = state.frames / dt;
  state.poses = 0; state.frames = 0; state.lastRate = now;
  const who = state.controls ? "you control the robot" : (state.controller ? `watching: ${state.controller} controls` : "nobody controls");
  const eng = state.engaged ? "engaged" : "not engaged (pinch both hands for half a second)";
  updateHud();
  statusEl.textContent = `${connected() ? `connected (${state.transport})` : "connecting"} · ${who} · ${eng}\n` +
    `poses ${state.poseHz.toFixed(0)}/s · frames ${state.frameHz.toFixed(1)}/s` +
    (state.held.length ? ` · holding: ${state.held.join(", ")}` : "");
}

// A scene of several robots: the page offers them; choosing one reloads the page driving it.
async function offerRobots() {
  const r = await fetch("/api/state");
  if (!r.ok) return;
  const robots = (await r.json()).robots || [];
  if (robots.length < 2) return;
  const pick = document.getElementById("robot");
  robots.forEach((name, k) => pick.add(new Option(`${k + 1}: ${name}`, String(k))));
  pick.value = ROBOT === null ? "0" : ROBOT;
  pick.onchange = () => {
    const q = new URLSearchParams(location.search);
    q.set("robot", pick.value);
    location.search = q.toString();
  };
  document.getElementById("robot-pick").hidden = false;
}

async function main() {
  setupGL();
  setupHud();
  connect();
  offerRobots().catch((e) => console.warn(`studio: could not list the scene's robots (${e})`));
  requestAnimationFrame(previewVideo);
  setInterval(showStatus, 1000);
  const ok = navigator.xr && await navigator.xr.isSessionSupported("immersive-vr").catch(() => false);
  if (!ok) {
    enterBtn.textContent = window.isSecureContext ? "WebXR is not available here" : "WebXR needs HTTPS (studio serve --lan)";
    return;
  }
  enterBtn.disabled = false;
  enterBtn.textContent = "Enter VR";
  enterBtn.onclick = () => enter().catch((e) => { statusEl.textContent = `could not start VR: ${e}`; });
}
main();
