(function(){
"use strict";
const D = JSON.parse(document.getElementById("psdm-data").textContent);
// Every value from the data that reaches markup goes through these: names as text,
// numbers only when they are finite numbers (a forged document holds anything).
const esc = s => String(s).replace(/[&<>"']/g, c => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);
const num = (v, d) => (typeof v === "number" && isFinite(v) ? v.toFixed(d) : "-");
const px = v => (typeof v === "number" && isFinite(v) ? Math.max(0, Math.round(v)) : 0);
const svg = document.querySelector("#arena svg");
const NS = "http://www.w3.org/2000/svg";
const F = D.frame;
const P = (x, y) => [(x - F.x0) * F.s, (F.y1 - y) * F.s];
function el(tag, attrs, parent){const e = document.createElementNS(NS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]); (parent || layer).appendChild(e); return e;}
const layer = document.createElementNS(NS, "g"); layer.setAttribute("id", "replay"); svg.appendChild(layer);
const recallG = el("g", {id: "recall-spots"});
const rays = el("g", {id: "rays"});
const spots = el("g", {id: "spots"});
const body = el("polygon", {id: "robot", fill: "#ff00c8", stroke: "black", "stroke-width": 1.5});
const nose = el("line", {id: "heading", stroke: "black", "stroke-width": 2.5});
const bumpG = el("g", {id: "bumps"});
// The graph navigator's plan (the points it aims along) and where it believes it is.
const planLine = el("polyline", {id: "plan", fill: "none", stroke: "#1f77b4", "stroke-width": 2.5, "stroke-dasharray": "6 3", visibility: "hidden"});
const estDot = el("circle", {id: "estimate", r: 7, fill: "none", stroke: "#1f77b4", "stroke-width": 2.5, visibility: "hidden"});
const estNose = el("line", {id: "estimate-heading", stroke: "#1f77b4", "stroke-width": 2.5, visibility: "hidden"});
const A = D.angles, R = D.robot;
// A perception group's [start, stop) in the layout (the arena's perception_layout); [0, 0] if the body has none.
const group = name => (D.layout.find(g => g[0] === name) || [name, 0, 0]).slice(1);
const photoAt = group("photo")[0], tiltedAt = group("tilted")[0], irAt = group("ir")[0], rangeAt = group("range")[0];
// A laser scanner's bins: a ray from the body centre as long as the bin's least range.
const rangeRays = A.range.map(() => el("line", {class: "scan", stroke: "#d62728", "stroke-width": 1.5, "stroke-opacity": 0.7}, rays));
const photoRays = A.photo.map(() => el("line", {stroke: "#e0b000", "stroke-width": 2}, rays));
const irRays = A.ir.map(() => el("line", {stroke: "#8a3fd0", "stroke-width": 2, "stroke-dasharray": "4 2"}, rays));
const tiltSpots = A.tilted.map(() => el("circle", {r: 4, stroke: "#0a0", "stroke-width": 1.5}, spots));
const bumpMarks = A.bump.map(() => el("circle", {r: 5, fill: "red", stroke: "black", visibility: "hidden"}, bumpG));
const slider = document.getElementById("slider");
document.getElementById("m0name").textContent = D.motor_names[0];
document.getElementById("m1name").textContent = D.motor_names[1];
document.getElementById("m1unit").textContent = D.motor_names[2];
const $ = id => document.getElementById(id);
// The current trial (C), its last step (T), its recall marks and sensor scales.
let C = null, T = 0, current = -1, K = 0, recallMarks = [], photoMax = 1, irMax = 1;
let step = 0, playing = false, timer = null;
const maxOf = (lo, hi) => { let m = 1e-9; for (const p of C.perceptions) for (let i = lo; i < hi; i++) m = Math.max(m, p[i] || 0); return m; };
function option(select, value, text){ const o = document.createElement("option"); o.value = value; o.textContent = text; select.appendChild(o); }
// The pickers, when the page holds several trials: methods in order of first
// appearance, then that method's trials.
const methods = [];
D.trials.forEach(t => { const m = String(t.method); if (!methods.includes(m)) methods.push(m); });
if (D.trials.length > 1) { $("pick").hidden = false; methods.forEach(m => option($("method"), m, m)); }
function fillTrials(method){ const s = $("trial"); s.textContent = "";
  D.trials.forEach((t, i) => { if (String(t.method) === method) option(s, i, t.label); }); }
function select(i){
  pause();
  current = Math.max(0, Math.min(D.trials.length - 1, i)); C = D.trials[current]; T = C.poses.length - 1;
  slider.max = T;
  // Only the current trial's path is drawn.
  D.trials.forEach((_, j) => { const g = document.getElementById("trial-" + j); if (g) g.setAttribute("visibility", j === current ? "visible" : "hidden"); });
  recallMarks.forEach(c => c.remove());
  K = C.recall ? C.recall.where[0].length : 0;
  recallMarks = [...Array(K)].map(() => el("circle", {fill: "#7a5fbf", "fill-opacity": 0.7, stroke: "white"}, recallG));
  photoMax = maxOf(...group("photo")); irMax = maxOf(...group("ir"));
  $("readings").textContent = "Readings " + C.readings + ".";
  $("belief-h").style.display = C.beliefs ? "" : "none"; $("belief").style.display = C.beliefs ? "" : "none";
  document.querySelector("h1").textContent = C.title;
  if (D.trials.length > 1) { const m = String(C.method); $("method").value = m; fillTrials(m); $("trial").value = String(current); }
  draw(0);
}
function pose(i){ return C.poses[Math.min(i, T)]; }
function draw(i){
  step = Math.max(0, Math.min(T, i)); slider.value = step;
  const [x, y, h] = pose(step), c = Math.cos(h), s = Math.sin(h);
  const cx = x + R.body_offset_m * c, cy = y + R.body_offset_m * s, L = R.length_m / 2, W = R.width_m / 2;
  const corners = [[L, W], [-L, W], [-L, -W], [L, -W]].map(([a, b]) => P(cx + c * a - s * b, cy + s * a + c * b));
  body.setAttribute("points", corners.map(p => p.join(",")).join(" "));
  const [nx, ny] = P(cx, cy), [tx, ty] = P(cx + L * c, cy + L * s);
  nose.setAttribute("x1", nx); nose.setAttribute("y1", ny); nose.setAttribute("x2", tx); nose.setAttribute("y2", ty);
  const k = Math.min(step, T - 1), p = C.perceptions[k] || [];
  const ray = (line, ang, v, max) => { const a = h + ang, mx = cx + R.photo_mount_radius_m * Math.cos(a), my = cy + R.photo_mount_radius_m * Math.sin(a);
    const len = 0.05 + 0.6 * (v || 0) / max, [x1, y1] = P(mx, my), [x2, y2] = P(mx + len * Math.cos(a), my + len * Math.sin(a));
    line.setAttribute("x1", x1); line.setAttribute("y1", y1); line.setAttribute("x2", x2); line.setAttribute("y2", y2); };
  A.photo.forEach((ang, j) => ray(photoRays[j], ang, p[photoAt + j], photoMax));
  A.ir.forEach((ang, j) => ray(irRays[j], ang, p[irAt + j], irMax));
  A.range.forEach((ang, j) => { const a = h + ang, v = p[rangeAt + j] || 0, [x1, y1] = P(cx, cy), [x2, y2] = P(cx + v * Math.cos(a), cy + v * Math.sin(a));
    const l = rangeRays[j]; l.setAttribute("x1", x1); l.setAttribute("y1", y1); l.setAttribute("x2", x2); l.setAttribute("y2", y2); });
  A.tilted.forEach((ang, j) => { const a = h + ang, [sx, sy] = P(cx + R.tilted_reach_m * Math.cos(a), cy + R.tilted_reach_m * Math.sin(a));
    const g = Math.round(255 * Math.max(0, Math.min(1, p[tiltedAt + j] || 0)));
    tiltSpots[j].setAttribute("cx", sx); tiltSpots[j].setAttribute("cy", sy); tiltSpots[j].setAttribute("fill", `rgb(${g},${g},${g})`); });
  const bits = step < T ? C.bumps[step] : 0;
  A.bump.forEach((ang, j) => { const a = h + ang, [bx, by] = P(cx + (L + 0.02) * Math.cos(a), cy + (L + 0.02) * Math.sin(a));
    bumpMarks[j].setAttribute("cx", bx); bumpMarks[j].setAttribute("cy", by);
    bumpMarks[j].setAttribute("visibility", (bits >> j) & 1 ? "visible" : "hidden"); });
  const beh = step < T ? C.behaviours[step] : C.behaviours[T - 1];
  $("behaviour").textContent = ["navigation", "avoidance", "recovery"][beh]; $("behaviour").className = "badge b" + beh;
  $("clock").textContent = `step ${step} / ${T}, t = ${(step * D.dt).toFixed(2)} s` + (step === T && C.outcome ? ` (${C.outcome})` : "");
  const m = C.motors ? C.motors[k] : null;
  $("speedv").textContent = m ? m[0].toFixed(3) : "-"; $("steerv").textContent = m ? m[1].toFixed(3) : "-";
  // Positive steering turns left (counter-clockwise): its bar grows right of the centre line.
  $("steerside").textContent = m && Math.abs(m[1]) >= 5e-4 ? (m[1] > 0 ? "left" : "right") : "";
  $("steerbar").setAttribute("class", m && m[1] < 0 ? "right" : "");
  const bar = (id, v, max) => { const w = Math.min(60, 60 * Math.abs(v) / max); $(id).setAttribute("x", v >= 0 ? 60 : 60 - w); $(id).setAttribute("width", w); };
  if (m) { bar("speedbar", m[0], D.limits[0]); bar("steerbar", m[1], D.limits[1]); }
  $("sensors").innerHTML = "<table>" + D.layout.map(([name, a, b]) => `<tr><td>${name === "ir" ? "IR" : name} 0-${b - a - 1}</td><td>${p.slice(a, b).map(v => num(v, 3)).join(" ")}</td></tr>`).join("")
    + (A.bump.length ? `<tr><td>bumps</td><td>${A.bump.map((_, j) => (bits >> j) & 1 ? "&#9679;" : "&#9675;").join(" ")}</td></tr>` : "") + "</table>";
  if (C.recall) {
    const r = C.recall, sal = r.saliency[k], wh = r.where[k];
    recallMarks.forEach((c, j) => { const w = wh[j];
      if (!w || w[0] == null || !sal[j]) { c.setAttribute("visibility", "hidden"); return; }
      const [rx, ry] = P(w[0], w[1]); c.setAttribute("cx", rx); c.setAttribute("cy", ry);
      c.setAttribute("r", 3 + 9 * Math.sqrt(sal[j])); c.setAttribute("visibility", "visible"); });
    const wts = r.weights[k], est = r.estimates[k];
    let rows = `<p class="note">${esc(K)} locations of highest saliency, purple discs where they were learned (area by saliency): `
      + sal.map(v => (v ? num(v, 3) : "-")).join(", ") + "</p><table><tr><th>term</th><th>weight</th><th>speed</th><th>steering</th></tr>";
    wts.forEach((w, j) => { if (w == null) return; rows += `<tr><td>${wts.length > 1 ? "bank " + j + " (t-" + j + ")" : "estimate"}</td><td>${num(w, 3)}</td>`
      + `<td>${num(est[j][0], 3)}</td><td><span class="bar" style="width:${Math.min(80, px(80 * Math.abs(est[j][1]) / 0.6))}px"></span> ${num(est[j][1], 3)}</td></tr>`; });
    const fz = r.fused[k];
    rows += `<tr><th>fused (eq. 6)</th><td></td><td>${num(fz[0], 3)}</td><td>${num(fz[1], 3)}</td></tr>`;
    $("recall").innerHTML = rows + "</table>";
  } else { $("recall").innerHTML = '<p class="note">No recall summary: the document is not a run of a saved navigator.</p>'; }
  const e = C.estimates ? C.estimates[k] : null, plan = C.plans ? C.plans[k] || [] : [];
  if (e && e.length === 3) { const [ex, ey] = P(e[0], e[1]), [hx, hy] = P(e[0] + 0.25 * Math.cos(e[2]), e[1] + 0.25 * Math.sin(e[2]));
    estDot.setAttribute("cx", ex); estDot.setAttribute("cy", ey); estNose.setAttribute("x1", ex); estNose.setAttribute("y1", ey);
    estNose.setAttribute("x2", hx); estNose.setAttribute("y2", hy); }
  estDot.setAttribute("visibility", e ? "visible" : "hidden"); estNose.setAttribute("visibility", e ? "visible" : "hidden");
  planLine.setAttribute("points", (e ? [e] : []).concat(plan).map(q => P(q[0], q[1]).join(",")).join(" "));
  planLine.setAttribute("visibility", plan.length ? "visible" : "hidden");
  if (C.estimates) $("localised").textContent = e ? `believes it is at (${num(e[0], 2)}, ${num(e[1], 2)}), heading ${num(e[2] * 180 / Math.PI, 0)} deg; plans ${plan.length} points ahead` : "lost: no confident estimate, no plan";
  $("localised-h").style.display = C.estimates ? "" : "none"; $("localised").style.display = C.estimates ? "" : "none";
  if (C.beliefs) { const b = C.beliefs[Math.min(k, C.beliefs.length - 1)];
    $("belief").innerHTML = "<table>" + C.destinations.map((n, j) => `<tr><td>${esc(n)}</td><td><span class="bar" style="width:${px(120 * b[j])}px"></span> ${num(b[j], 3)}</td></tr>`).join("") + "</table>"; }
}
function tick(){ if (step >= T) { pause(); return; } draw(step + 1); }
function play(){ if (step >= T) draw(0); playing = true; $("play").innerHTML = "&#10074;&#10074; pause";
  clearInterval(timer); timer = setInterval(tick, 1000 * D.dt / parseFloat($("speed").value)); }
function pause(){ playing = false; $("play").innerHTML = "&#9654; play"; clearInterval(timer); }
$("play").addEventListener("click", () => playing ? pause() : play());
slider.addEventListener("input", () => draw(parseInt(slider.value, 10)));
$("speed").addEventListener("change", () => { if (playing) play(); });
$("method").addEventListener("change", () => { const m = $("method").value;
  select(D.trials.findIndex(t => String(t.method) === m)); });
$("trial").addEventListener("change", () => select(parseInt($("trial").value, 10)));
document.addEventListener("keydown", e => {
  if (e.target.tagName === "SELECT") return;
  if (e.key === " ") { e.preventDefault(); playing ? pause() : play(); }
  else if (e.key === "ArrowRight") { pause(); draw(step + 1); }
  else if (e.key === "ArrowLeft") { pause(); draw(step - 1); }
  else if (e.key === "Home") { pause(); draw(0); }
  else if (e.key === "End") { pause(); draw(T); }
  else if (e.key === "+" || e.key === "-") { const s = $("speed"); s.selectedIndex = Math.max(0, Math.min(s.options.length - 1, s.selectedIndex + (e.key === "+" ? 1 : -1))); if (playing) play(); }
});
window.psdmReplay = {get steps(){ return T; }, setStep: draw, get step(){ return step; }, pixel: P,
  select, get trial(){ return current; }, trials: D.trials.length};
select(typeof D.initial === "number" ? D.initial : 0);
})();
