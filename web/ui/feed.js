// studio: the stereo feed over WebRTC, shared by the headset page (web/xr/xr.js) and the laptop
// UI's feed panel (web/ui/overlay.js). Served as /ui/feed.js; a plain script that sets
// window.StudioFeed (no build step).
//
// The server (studio/server/rtc.py) sends the camera's newest pair, left | right, as one video
// track, and announces every frame on the data channel: {"type": "frame", pts, stamp, seq,
// marker}. The RTP timestamps the page sees are pts plus a random origin (mod 2^32); the origin is
// the one difference every drawn frame shares with some announced frame, so after a few frames
// each drawn frame has its capture time (the server's perf_counter clock, s) and its seq, as the
// websocket's frame header gives them.
//
// A page draws a frame, then calls `drawn(stamp)`: `StudioFeed.log` keeps when (Date.now(), ms)
// each frame was drawn and when it was captured, for benchmarks/wan.py and the tests.
(() => {
  "use strict";
  const OPEN_MS = 15000; // a data channel not open this long after the answer: give up on WebRTC
  // (a few round trips on a WAN, seconds on a loaded machine; the server waits 30 s: rtc.py)
  const GATHER_MS = 3000; // the offer carries every candidate gathered by then (no trickle)
  const KEEP = 300; // announced frames kept for matching (10 s at 30 Hz)
  const VOTES = 4; // drawn frames that must agree on the RTP origin before it is believed
  const LOG_MAX = 20000; // drawn frames kept in the log (11 min at 30 Hz)

  /** [drawn at (Date.now(), ms), captured at (server perf_counter, s)] per drawn frame. */
  const log = [];
  function drawn(stamp) {
    if (stamp === null || stamp === undefined) return;
    log.push([Date.now(), stamp]);
    if (log.length > LOG_MAX) log.splice(0, log.length - LOG_MAX);
  }

  /** WebRTC is wanted: the browser has it, ?transport=ws does not forbid it, not too many failures. */
  function wanted(failures, tries) {
    return typeof window.RTCPeerConnection === "function" &&
      new URLSearchParams(location.search).get("transport") !== "ws" && failures < tries;
  }

  /** The announced frames, and which one an RTP timestamp is. */
  class FrameClock {
    constructor() {
      this.sent = new Map(); // pts -> announcement
      this.origin = null;
      this.votes = new Map(); // candidate origin -> drawn frames that agree
      this.misses = 0;
    }
    announce(m) {
      this.sent.set(m.pts >>> 0, m);
      if (this.sent.size > KEEP) this.sent.delete(this.sent.keys().next().value);
    }
    /** The announcement of the frame with RTP timestamp `rtp`, or null (not known, or not yet). */
    frame(rtp) {
      if (this.origin !== null) {
        const m = this.sent.get((rtp - this.origin) >>> 0);
        if (m) { this.misses = 0; return m; }
        if (++this.misses < 30) return null; // its announcement was lost (unreliable channel)
        this.origin = null; // a new stream: find its origin again
        this.votes.clear();
      }
      for (const pts of this.sent.keys()) {
        const d = (rtp - pts) >>> 0;
        this.votes.set(d, (this.votes.get(d) || 0) + 1);
      }
      let best = null, n1 = 0, n2 = 0;
      for (const [d, n] of this.votes) {
        if (n > n1) { n2 = n1; n1 = n; best = d; } else if (n > n2) n2 = n;
      }
      if (n1 >= VOTES && n1 >= 2 * n2) {
        this.origin = best;
        this.votes.clear();
        this.misses = 0;
        return this.sent.get((rtp - best) >>> 0) || null;
      }
      return null;
    }
  }

  /**
   * One WebRTC feed: the page's offer to `path` (/api/rtc/offer for a headset, /api/rtc/watch for a
   * page that only watches), the track in a hidden <video>, the channel for messages both ways.
   * `onMessage(m)` gets every message from the server but the frame announcements.
   */
  class Feed {
    /** `extra`: more fields of the offer's body (a headset's `robot`: which robot of the scene it drives). */
    constructor(path, onMessage, extra = {}) {
      this.path = path;
      this.onMessage = onMessage;
      this.extra = extra;
      this.pc = null;
      this.channel = null;
      this.clock = new FrameClock();
      this.rtp = null; // the RTP timestamp of the frame the video shows now (null: not known)
      this.takenRtp = null; // the RTP timestamp take() last saw
      this.shown = -1;
      this.video = Object.assign(document.createElement("video"), { muted: true, playsInline: true, autoplay: true });
      // in the page (a video not laid out decodes nothing) but not seen
      this.video.style.cssText = "position:fixed;left:0;top:0;width:2px;height:2px;opacity:0.01;pointer-events:none";
      document.body.appendChild(this.video);
      this.closed = false;
      this.pinger = null;
    }

    /** Negotiate; resolves once the channel is open. Throws (the caller closes and falls back). */
    async open() {
      const cfg = await (await fetch("/api/rtc")).json();
      const pc = this.pc = new RTCPeerConnection({ iceServers: cfg.ice_servers });
      pc.addTransceiver("video", { direction: "recvonly" });
      const channel = pc.createDataChannel("studio", { ordered: false, maxRetransmits: 0 }); // a late pose is worth nothing
      pc.ontrack = (ev) => {
        this.video.srcObject = new MediaStream([ev.track]);
        this.video.play().catch(() => {});
        if (this.video.requestVideoFrameCallback) this.video.requestVideoFrameCallback(this._onVideoFrame.bind(this));
      };
      await pc.setLocalDescription(await pc.createOffer());
      await new Promise((done) => {
        if (pc.iceGatheringState === "complete") return done();
        pc.addEventListener("icegatheringstatechange", () => pc.iceGatheringState === "complete" && done());
        setTimeout(done, GATHER_MS);
      });
      const r = await fetch(this.path, { method: "POST", headers: { "Content-Type": "application/json" },
        body: JSON.stringify({ ...this.extra, type: "offer", sdp: pc.localDescription.sdp }) });
      const answer = await r.json();
      if (!r.ok) throw new Error(`the server refused the offer: ${answer.error}`);
      await pc.setRemoteDescription({ type: "answer", sdp: answer.sdp });
      await new Promise((open, fail) => {
        channel.onopen = open;
        setTimeout(() => fail(new Error("the data channel did not open")), OPEN_MS);
      });
      channel.onmessage = (ev) => {
        const m = JSON.parse(ev.data);
        if (m.type === "frame") this.clock.announce(m);
        else this.onMessage(m);
      };
      this.channel = channel;
      // a peer not heard from is dropped (a closed tab says nothing): a page that only watches
      // sends nothing else between its acknowledgements
      this.pinger = setInterval(() => this.send({ type: "ping" }), 1000);
    }

    /** Call `lost()` once when the peer goes (channel closed, connection failed or closed). */
    onLost(lost) {
      let once = false;
      const go = () => { if (!once && !this.closed) { once = true; lost(); } };
      this.channel.onclose = go;
      this.pc.onconnectionstatechange = () => ["failed", "closed"].includes(this.pc.connectionState) && go();
    }

    _onVideoFrame(now, meta) {
      if (this.closed) return;
      this.rtp = meta.rtpTimestamp === undefined ? null : meta.rtpTimestamp;
      this.video.requestVideoFrameCallback(this._onVideoFrame.bind(this));
    }

    send(obj) {
      if (this.channel && this.channel.readyState === "open") this.channel.send(JSON.stringify(obj));
    }

    /** A new video frame to draw since the last call: {seq, stamp, marker} (null where its
     * announcement is not known), or null when the video shows nothing new. */
    take() {
      const v = this.video;
      if (!this.channel || v.readyState < 2 || !v.videoWidth) return null;
      const decoded = v.getVideoPlaybackQuality().totalVideoFrames;
      if (decoded === this.shown) return null;
      this.shown = decoded;
      // the frame the video shows is the one its last video-frame callback named, unless a newer
      // one was decoded since without a callback yet: then which frame it is is not known (and
      // the older frame's capture time must not be logged for it a second time)
      const fresh = this.rtp !== null && this.rtp !== this.takenRtp;
      this.takenRtp = this.rtp;
      const m = fresh ? this.clock.frame(this.rtp) : null;
      return { seq: m ? m.seq : decoded, stamp: m ? m.stamp : null, marker: m ? m.marker : -1 };
    }

    /** Bytes of the video track received so far (payload and RTP headers). */
    async bytes() {
      let n = 0;
      if (!this.pc) return n;
      (await this.pc.getStats()).forEach((r) => {
        if (r.type === "inbound-rtp" && r.kind === "video") n += (r.bytesReceived || 0) + (r.headerBytesReceived || 0);
      });
      return n;
    }

    close() {
      this.closed = true;
      clearInterval(this.pinger);
      if (this.channel) this.channel.onclose = null;
      if (this.pc) { this.pc.onconnectionstatechange = null; this.pc.close(); }
      this.video.srcObject = null;
      this.video.remove();
    }
  }

  window.StudioFeed = { Feed, FrameClock, wanted, drawn, log };
})();
