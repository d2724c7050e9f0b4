// epicycle soccer replay viewer: draws a recording (JSON lines: a header, then frames) on a
// canvas. No build step; the page embeds this file and, when self-contained, the recording.
"use strict";
(function () {
  const ROLE_COLOURS = { attacker: "#ff6b6b", goalkeeper: "#ffd43b", defender: "#74c0fc" };
  const canvas = document.getElementById("field");
  const ctx = canvas.getContext("2d");
  // `clock` is the playback time in recorded seconds. It accumulates across timer ticks: a tick
  // (~33 ms, times the speed) is shorter than a recorded step, so a clock rebuilt at each tick from
  // the current recorded frame's time would never reach the next frame (the replay froze so).
  let header = null, frames = [], index = 0, playing = true, last = null, clock = 0;

  function parse(text) {
    header = null; frames = [];
    for (const line of text.split("\n")) {
      if (!line.trim()) continue;
      const v = JSON.parse(line);
      if (v.type === "header") header = v; else frames.push(v);
    }
    const seek = document.getElementById("seek");
    seek.max = Math.max(0, frames.length - 1);
    const title = document.getElementById("title");
    if (header) title.textContent = "scenario " + header.scenario + " (seed " + header.seed + ")";
    const m = /t=([0-9.]+)/.exec(location.hash);
    index = 0;
    if (m) { index = frameAt(parseFloat(m[1])); playing = false; }
    clock = frames.length ? frames[index].t : 0;
    document.getElementById("play").textContent = playing ? "pause" : "play";
    draw();
  }

  function frameAt(t) {
    let i = 0;
    while (i + 1 < frames.length && frames[i + 1].t <= t) i++;
    return i;
  }

  function config() {
    return (header && header.config) || { field_length: 4.2, field_width: 2.7, goal_width: 0.6,
      area_depth: 0.65, area_width: 1.0, robot_radius: 0.15, ball_radius: 0.04 };
  }

  function draw() {
    const c = config();
    const margin = 0.25;
    const scale = Math.min(canvas.width / (c.field_length + 2 * margin), canvas.height / (c.field_width + 2 * margin));
    const X = (x) => canvas.width / 2 + x * scale;
    const Y = (y) => canvas.height / 2 - y * scale;
    ctx.fillStyle = "#2e7d32"; ctx.fillRect(0, 0, canvas.width, canvas.height);
    ctx.strokeStyle = "#ffffff"; ctx.lineWidth = 2;
    const hx = c.field_length / 2, hy = c.field_width / 2;
    ctx.strokeRect(X(-hx), Y(hy), c.field_length * scale, c.field_width * scale);
    ctx.beginPath(); ctx.moveTo(X(0), Y(hy)); ctx.lineTo(X(0), Y(-hy)); ctx.stroke();
    ctx.beginPath(); ctx.arc(X(0), Y(0), 0.3 * scale, 0, 2 * Math.PI); ctx.stroke();
    // Goal areas (ours on the left, shaded) and goals.
    ctx.fillStyle = "rgba(255,255,255,0.12)";
    ctx.fillRect(X(-hx), Y(c.area_width / 2), c.area_depth * scale, c.area_width * scale);
    ctx.strokeRect(X(-hx), Y(c.area_width / 2), c.area_depth * scale, c.area_width * scale);
    ctx.strokeRect(X(hx - c.area_depth), Y(c.area_width / 2), c.area_depth * scale, c.area_width * scale);
    ctx.fillStyle = "#4dabf7"; ctx.fillRect(X(-hx) - 10, Y(c.goal_width / 2), 10, c.goal_width * scale);
    ctx.fillStyle = "#ffd43b"; ctx.fillRect(X(hx), Y(c.goal_width / 2), 10, c.goal_width * scale);
    ctx.fillStyle = "#ffffff"; ctx.font = "12px system-ui";
    ctx.fillText("own goal area", X(-hx) + 4, Y(c.area_width / 2) - 4);
    const f = frames[index];
    if (!f) { ctx.fillText("no recording loaded: open a JSON-lines file", 20, 20); return; }
    // Ball.
    ctx.fillStyle = "#ff922b"; ctx.beginPath();
    ctx.arc(X(f.ball[0]), Y(f.ball[1]), Math.max(4, c.ball_radius * scale), 0, 2 * Math.PI); ctx.fill();
    // Robots.
    let bench = 0;
    for (const r of f.robots) {
      let x = X(r.x), y = Y(r.y);
      const colour = ROLE_COLOURS[r.role] || "#adb5bd";
      if (!r.on_field) { x = 30 + 40 * bench++; y = canvas.height - 22; }
      ctx.globalAlpha = r.on_field ? 1 : 0.45;
      ctx.fillStyle = colour; ctx.strokeStyle = "#111"; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.arc(x, y, c.robot_radius * scale, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
      ctx.beginPath(); ctx.moveTo(x, y);
      ctx.lineTo(x + Math.cos(r.heading) * c.robot_radius * scale * 1.4, y - Math.sin(r.heading) * c.robot_radius * scale * 1.4);
      ctx.stroke();
      ctx.fillStyle = "#111"; ctx.font = "bold 14px system-ui"; ctx.textAlign = "center";
      ctx.fillText(String(r.id), x, y + 5);
      ctx.fillStyle = "#fff"; ctx.font = "11px system-ui";
      const label = (r.role || "-") + (r.on_field ? "" : " (removed)");
      ctx.fillText(label, x, y - c.robot_radius * scale - 14);
      if (r.action) ctx.fillText(short(r.action), x, y - c.robot_radius * scale - 2);
      if (r.area_reading !== null && r.area_reading !== undefined) {
        ctx.fillStyle = r.area_reading ? "#8ce99a" : "#ff8787";
        ctx.fillText(r.area_reading ? "area free" : "area occupied", x, y + c.robot_radius * scale + 14);
      }
      ctx.textAlign = "left"; ctx.globalAlpha = 1;
    }
    // Recent violations flash on the field.
    const recent = eventsUntil(index).filter((e) => e.kind === "violation" && f.t - e.t < 3);
    if (recent.length) {
      ctx.fillStyle = "#ff6b6b"; ctx.font = "bold 16px system-ui";
      ctx.fillText("TWO-DEFENDER VIOLATION: robot " + recent[recent.length - 1].robot, X(-hx) + 10, Y(hy) + 20);
    }
    panel(f);
  }

  function short(action) { return action.replace(/^\(|\)$/g, "").replace(/ me$/, ""); }

  function eventsUntil(i) {
    const out = [];
    for (let k = 0; k <= i && k < frames.length; k++) for (const e of frames[k].events) out.push(e);
    return out;
  }

  function panel(f) {
    document.getElementById("time").textContent = f.t.toFixed(1) + " s";
    document.getElementById("seek").value = index;
    const body = document.querySelector("#robots tbody");
    body.innerHTML = "";
    for (const r of f.robots) {
      const tr = document.createElement("tr");
      const node = r.node === null || r.node === undefined ? "-" : "n" + r.node;
      tr.innerHTML = "<td>" + r.id + (r.on_field ? "" : " (off)") + "</td><td class='role-" + (r.role || "") + "'>" +
        (r.role || "-") + "</td><td>" + (r.plan || "-") + " " + node + " <code>" + esc(r.action || "") + "</code></td>" +
        "<td class='belief'>" + belief(r) + "</td>";
      body.appendChild(tr);
    }
    const until = eventsUntil(index);
    const all = until.filter((e) => e.kind !== "sensing-loop" && e.kind !== "recovery");
    const loops = until.filter((e) => e.kind === "sensing-loop").length;
    const violations = all.filter((e) => e.kind === "violation").length;
    const changes = all.filter((e) => e.kind === "role-change").length;
    document.getElementById("counts").textContent =
      "role changes " + changes + ", violations " + violations + ", sensing loops " + loops;
    const sent = f.messages_sent || 0, lost = f.messages_lost || 0;
    document.getElementById("radio").textContent = "messages sent " + sent + ", lost " + lost +
      (sent ? " (" + (100 * lost / sent).toFixed(0) + " %)" : "") +
      (header && header.config ? "; loss " + header.config.message_loss + ", noise " + (header.noise || 0) : "");
    const box = document.getElementById("events");
    box.innerHTML = all.slice(-40).reverse().map((e) =>
      "<div class='ev ev-" + e.kind + "'>" + e.t.toFixed(2).padStart(6) + " " + esc(e.text) + "</div>").join("");
  }

  // One chip per fluent of the running plan: known true, known false or unknown.
  function belief(r) {
    const chips = (r.belief || []).map(([name, value]) => {
      const cls = value === true ? "b-true" : value === false ? "b-false" : "b-unknown";
      const text = short(name) + (value === null || value === undefined ? "?" : "");
      return "<span class='" + cls + "'>" + esc(text) + "</span>";
    });
    return chips.join("") || "-";
  }

  function esc(s) { return String(s).replace(/[&<>]/g, (ch) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;" }[ch])); }

  // Playback runs on a timer rather than requestAnimationFrame: headless browsers (and the
  // viewer's browser test) produce no animation frames unless something is being painted, while
  // timers follow the clock, virtual or real. Elapsed time comes from performance.now().
  const TICK_MS = 1000 / 30;
  function tick() {
    const now = performance.now();
    if (playing && frames.length && last !== null) {
      const speed = parseFloat(document.getElementById("speed").value);
      clock += ((now - last) / 1000) * speed;
      const next = frameAt(clock);
      if (next !== index) { index = next; draw(); }
      if (index >= frames.length - 1) playing = false;
    }
    last = now;
    setTimeout(tick, TICK_MS);
  }

  document.getElementById("play").onclick = () => {
    playing = !playing;
    if (playing && index >= frames.length - 1) { index = 0; clock = frames.length ? frames[0].t : 0; }
    document.getElementById("play").textContent = playing ? "pause" : "play";
  };
  document.getElementById("seek").oninput = (e) => {
    index = parseInt(e.target.value, 10);
    clock = frames.length ? frames[index].t : 0;
    draw();
  };
  document.getElementById("file").onchange = (e) => {
    const file = e.target.files[0];
    if (file) file.text().then(parse);
  };

  const inline = document.getElementById("recording");
  if (inline) parse(inline.textContent);
  else if (window.RECORDING_URL) fetch(window.RECORDING_URL).then((r) => r.text()).then(parse);
  else draw();
  setTimeout(tick, TICK_MS);
})();
