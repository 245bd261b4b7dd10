"use strict";
// The teleop page: sends the controller (a Quest controller in immersive VR, or a virtual one moved with the
// mouse and keys) to the recorder at the display's frame rate, and draws the scene the recorder streams back.
// Plain WebGL 1, no libraries: boxes with one directional light.

const status = {
  connected: false, everConnected: false, webgl: false, error: "", xr: false,
  framesDrawn: 0, scenesReceived: 0, sent: 0, hello: null, scene: null,
};
window.teleopStatus = status;  // read by the tests and handy in the browser console

// ---- the sim world in the page's (WebXR) frame -----------------------------------------------------------
// The inverse of mapping.py's CALIBRATIONS["webxr"] (sim = [-z, -x, y]): xr = [-y, z, -x] + OFFSET, which puts
// the table top at waist height in front of a user standing behind the robot base.
const OFFSET = [0.0, 0.75, -0.9];
const XR_FROM_SIM = new Float32Array([0, 0, -1, 0, -1, 0, 0, 0, 0, 1, 0, 0, ...OFFSET, 1]);

// ---- 4x4 column-major matrices, as WebGL and WebXR use them ----------------------------------------------
function multiply(a, b) {
  const out = new Float32Array(16);
  for (let c = 0; c < 4; c++)
    for (let r = 0; r < 4; r++) {
      let sum = 0;
      for (let k = 0; k < 4; k++) sum += a[k * 4 + r] * b[c * 4 + k];
      out[c * 4 + r] = sum;
    }
  return out;
}
function perspective(fovy, aspect, near, far) {
  const f = 1 / Math.tan(fovy / 2), m = new Float32Array(16);
  m[0] = f / aspect; m[5] = f; m[10] = (far + near) / (near - far); m[11] = -1; m[14] = (2 * far * near) / (near - far);
  return m;
}
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const normalize = (a) => { const n = Math.hypot(...a) || 1; return [a[0] / n, a[1] / n, a[2] / n]; };
function lookAt(eye, center, up) {
  const z = normalize(sub(eye, center)), x = normalize(cross(up, z)), y = cross(z, x);
  return new Float32Array([x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0,
    -dot(x, eye), -dot(y, eye), -dot(z, eye), 1]);
}
// translate(t) * rotate(q = [w, x, y, z], MuJoCo's order) * scale(s)
function pose(t, q, s) {
  const [w, x, y, z] = q;
  const r = [1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y),
    2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x),
    2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)];
  return new Float32Array([r[0] * s[0], r[1] * s[0], r[2] * s[0], 0, r[3] * s[1], r[4] * s[1], r[5] * s[1], 0,
    r[6] * s[2], r[7] * s[2], r[8] * s[2], 0, t[0], t[1], t[2], 1]);
}
const NO_ROTATION = [1, 0, 0, 0];
// A box of half-thickness h from point a to point b.
function segment(a, b, h) {
  const d = sub(b, a), length = Math.hypot(...d) || 1e-6, z = normalize(d);
  const x = normalize(cross(Math.abs(z[2]) < 0.9 ? [0, 0, 1] : [1, 0, 0], z)), y = cross(z, x);
  const m = [a[0] + d[0] / 2, a[1] + d[1] / 2, a[2] + d[2] / 2];
  return new Float32Array([x[0] * h, x[1] * h, x[2] * h, 0, y[0] * h, y[1] * h, y[2] * h, 0,
    z[0] * length / 2, z[1] * length / 2, z[2] * length / 2, 0, m[0], m[1], m[2], 1]);
}

// ---- WebGL ---------------------------------------------------------------------------------------------
const canvas = document.getElementById("view");
const gl = canvas.getContext("webgl", { xrCompatible: true, antialias: true });
let program = null, uniforms = {};

function fail(message) {
  status.error = message;
  const box = document.getElementById("webgl-error");
  box.textContent = message;
  box.hidden = false;
}

function compile(type, source) {
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(shader));
  return shader;
}

function setupWebGL() {
  program = gl.createProgram();
  gl.attachShader(program, compile(gl.VERTEX_SHADER, `
    attribute vec3 aPosition; attribute vec3 aNormal;
    uniform mat4 uProjection, uView, uModel; varying vec3 vNormal;
    void main() {
      vNormal = (uModel * vec4(aNormal, 0.0)).xyz;
      gl_Position = uProjection * uView * uModel * vec4(aPosition, 1.0); }`));
  gl.attachShader(program, compile(gl.FRAGMENT_SHADER, `
    precision mediump float; uniform vec4 uColor; uniform vec3 uLight; uniform mat4 uFrame; varying vec3 vNormal;
    void main() {
      float light = max(dot(normalize((uFrame * vec4(vNormal, 0.0)).xyz), uLight), 0.0);
      gl_FragColor = vec4(uColor.rgb * (0.4 + 0.6 * light), uColor.a); }`));
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(program));
  for (const name of ["uProjection", "uView", "uModel", "uColor", "uLight", "uFrame"])
    uniforms[name] = gl.getUniformLocation(program, name);
  // The unit cube [-1, 1]^3: 6 faces x 2 triangles, a normal per face.
  const data = [];
  for (let axis = 0; axis < 3; axis++)
    for (const sign of [-1, 1]) {
      const n = [0, 0, 0]; n[axis] = sign;
      const u = [0, 0, 0]; u[(axis + 1) % 3] = 1;
      const v = [0, 0, 0]; v[(axis + 2) % 3] = 1;
      const corner = (a, b) => [0, 1, 2].map((k) => n[k] + a * u[k] + b * v[k]);
      const quad = sign > 0 ? [[-1, -1], [1, -1], [1, 1], [-1, -1], [1, 1], [-1, 1]]
                            : [[-1, -1], [1, 1], [1, -1], [-1, -1], [-1, 1], [1, 1]];
      for (const [a, b] of quad) data.push(...corner(a, b), ...n);
    }
  const buffer = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
  gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(data), gl.STATIC_DRAW);
  gl.useProgram(program);
  const position = gl.getAttribLocation(program, "aPosition"), normal = gl.getAttribLocation(program, "aNormal");
  gl.enableVertexAttribArray(position);
  gl.vertexAttribPointer(position, 3, gl.FLOAT, false, 24, 0);
  gl.enableVertexAttribArray(normal);
  gl.vertexAttribPointer(normal, 3, gl.FLOAT, false, 24, 12);
  gl.enable(gl.DEPTH_TEST);
  gl.enable(gl.CULL_FACE);
  gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
  gl.uniform3fv(uniforms.uLight, normalize([0.3, 1.0, 0.5]));
  status.webgl = true;
}

if (!gl) fail("WebGL is not available in this browser: the scene cannot be drawn. Enable WebGL (hardware " +
  "acceleration or SwiftShader) and reload.");
else {
  try { setupWebGL(); } catch (error) { fail(`WebGL set-up failed: ${error.message}`); }
}

function box(model, color) {
  gl.uniformMatrix4fv(uniforms.uModel, false, model);
  gl.uniform4fv(uniforms.uColor, color);
  gl.drawArrays(gl.TRIANGLES, 0, 36);
}

const GREY = [0.8, 0.8, 0.82, 1], DARK = [0.35, 0.36, 0.4, 1], YELLOW = [1, 0.85, 0.2, 1];

// Everything of the sim, in sim coordinates (uView carries XR_FROM_SIM).
function drawSim(scene) {
  const hello = status.hello;
  box(pose(hello.table.center, NO_ROTATION, hello.table.half), [0.55, 0.5, 0.45, 1]);
  box(pose([-0.6, 0, 0.05], NO_ROTATION, [0.07, 0.07, 0.05]), DARK);
  if (!scene) return;
  const [x, y, z] = scene.ee, hand = [x, y, z + 0.075], shoulder = [-0.6, 0, 0.36];
  box(segment([-0.6, 0, 0.1], shoulder, 0.045), GREY);
  box(segment(shoulder, [x, y, z + 0.2], 0.04), GREY);
  box(segment([x, y, z + 0.2], hand, 0.03), GREY);
  box(pose(hand, NO_ROTATION, [0.02, 0.09, 0.025]), GREY);
  for (const side of [-1, 1]) box(pose([x, y + side * (scene.width / 2 + 0.006), z + 0.02], NO_ROTATION,
    [0.01, 0.006, 0.03]), DARK);
  box(pose(scene.target, NO_ROTATION, [0.006, 0.006, 0.006]), YELLOW);
  const h = hello.cube_half;
  scene.objects.forEach((o, k) => box(pose(o.slice(0, 3), o.slice(3, 7), [h, h, h]), hello.object_colors[k]));
  // Goal markers last, see-through, without hiding what is behind them.
  gl.enable(gl.BLEND);
  gl.depthMask(false);
  scene.goals.forEach((g, k) => box(pose(g, NO_ROTATION, [h, h, h]), [...hello.object_colors[k].slice(0, 3), 0.35]));
  gl.depthMask(true);
  gl.disable(gl.BLEND);
}

function drawFrame(projection, view) {
  gl.uniformMatrix4fv(uniforms.uProjection, false, projection);
  gl.uniformMatrix4fv(uniforms.uFrame, false, XR_FROM_SIM);
  if (status.hello) {
    gl.uniformMatrix4fv(uniforms.uView, false, multiply(view, XR_FROM_SIM));
    drawSim(status.scene);
  }
  if (status.xr) {  // the controller in the user's hand (in the page's frame), orange while the clutch is held
    gl.uniformMatrix4fv(uniforms.uFrame, false, pose([0, 0, 0], NO_ROTATION, [1, 1, 1]));
    gl.uniformMatrix4fv(uniforms.uView, false, view);
    const [qx, qy, qz, qw] = controller.quat;
    const color = controller.clutch ? [1, 0.55, 0.1, 1] : [0.3, 0.8, 1, 1];
    box(pose(controller.pos, [qw, qx, qy, qz], [0.015, 0.015, 0.05]), color);
  }
  status.framesDrawn += 1;
}

// ---- the controller: the headset's, or the virtual one of the mouse/keyboard fallback -----------------------
const controller = { pos: [0.15, 1.0, -0.3], quat: [0, 0, 0, 1], grip: 0, clutch: false, mark: false, finish: false };
status.controller = controller;
const held = new Set();
const MOVE_KEYS = {  // in the page's frame: W forward (-z), A left (-x), R up (+y)
  KeyW: [0, 0, -1], KeyS: [0, 0, 1], KeyA: [-1, 0, 0], KeyD: [1, 0, 0], KeyR: [0, 1, 0], KeyF: [0, -1, 0],
};
const SPEED = 0.25;  // m/s of a held key
const DRAG = 0.0015;  // m per pixel of mouse drag

const toggleClutch = () => { controller.clutch = !controller.clutch; };
const toggleGripper = () => { controller.grip = controller.grip > 0.5 ? 0 : 1; };
const pressMark = () => { controller.mark = true; };
const pressFinish = () => { controller.finish = true; };
window.addEventListener("keydown", (event) => {
  if (event.repeat) return;
  held.add(event.code);
  if (event.code === "KeyC") toggleClutch();
  else if (event.code === "Space") toggleGripper();
  else if (event.code === "KeyM") pressMark();
  else if (event.code === "Enter") pressFinish();
  else if (!(event.code in MOVE_KEYS)) return;
  event.preventDefault();
});
window.addEventListener("keyup", (event) => held.delete(event.code));
window.addEventListener("blur", () => held.clear());
let dragging = null;
canvas.addEventListener("mousedown", (event) => { dragging = [event.clientX, event.clientY]; });
window.addEventListener("mouseup", () => { dragging = null; });
window.addEventListener("mousemove", (event) => {
  if (!dragging) return;
  controller.pos[0] += DRAG * (event.clientX - dragging[0]);
  controller.pos[2] += DRAG * (event.clientY - dragging[1]);
  dragging = [event.clientX, event.clientY];
});
canvas.addEventListener("wheel", (event) => { controller.pos[1] -= 0.0005 * event.deltaY; event.preventDefault(); },
  { passive: false });
const BUTTON_ACTIONS = [
  ["clutch", toggleClutch], ["gripper", toggleGripper], ["mark", pressMark], ["finish", pressFinish],
];
for (const [id, action] of BUTTON_ACTIONS)
  document.getElementById(id).addEventListener("click", (event) => { action(); event.target.blur(); });

function moveWithKeys(dt) {
  for (const code of held)
    if (code in MOVE_KEYS) for (let k = 0; k < 3; k++) controller.pos[k] += SPEED * dt * MOVE_KEYS[code][k];
}

function readXRController(frame, space) {
  const sources = [...frame.session.inputSources].filter((s) => s.gripSpace);
  const source = sources.find((s) => s.handedness === "right") || sources[0];
  if (!source) return;
  const found = frame.getPose(source.gripSpace, space);
  if (found) {
    const { position: p, orientation: o } = found.transform;
    controller.pos = [p.x, p.y, p.z];
    controller.quat = [o.x, o.y, o.z, o.w];
  }
  const pad = source.gamepad;
  if (!pad) return;
  const pressed = (i) => Boolean(pad.buttons[i] && pad.buttons[i].pressed);
  controller.clutch = pressed(0);  // trigger, held
  const stick = pad.axes.length > 3 ? pad.axes[3] : 0;  // thumbstick forward is negative
  if (stick < -0.6) controller.grip = 1;
  else if (stick > 0.6) controller.grip = 0;
  controller.mark = pressed(4);  // A
  controller.finish = pressed(5);  // B
}

// ---- the socket ------------------------------------------------------------------------------------------
const token = new URLSearchParams(location.search).get("token") || "";
let socket = null;

function connect() {
  const scheme = location.protocol === "https:" ? "wss:" : "ws:";
  socket = new WebSocket(`${scheme}//${location.host}/ws?token=${encodeURIComponent(token)}`);
  socket.onopen = () => { status.connected = status.everConnected = true; };
  socket.onmessage = (event) => {
    const message = JSON.parse(event.data);
    if (message.type === "hello") status.hello = message;
    else if (message.type === "scene") { status.scene = message; status.scenesReceived += 1; }
  };
  socket.onclose = () => { status.connected = false; setTimeout(connect, 1000); };
}
if (token) connect();
else status.error = "no token in the URL: open the address the recorder printed";

function send() {
  if (!socket || socket.readyState !== WebSocket.OPEN || !status.hello || !status.hello.accept_input) return;
  const buttons = [];
  if (controller.clutch) buttons.push("clutch");
  if (controller.mark) buttons.push("mark");
  if (controller.finish) buttons.push("finish");
  socket.send(JSON.stringify({ t: performance.now() / 1000, pos: controller.pos, quat: controller.quat,
    grip: controller.grip, buttons }));
  status.sent += 1;
  // Keyboard and button presses last one message, so that each is one press; XR buttons are re-read every frame.
  if (!status.xr) controller.mark = controller.finish = false;
}

// ---- the panel ---------------------------------------------------------------------------------------------
const panel = (id) => document.getElementById(id);
function updatePanel() {
  const c = panel("connection");
  c.textContent = status.connected ? "connected" : status.everConnected ? "disconnected, reconnecting…"
    : token ? "not connected (server down or wrong token?)" : status.error;
  c.className = status.connected ? "good" : "bad";
  const s = status.scene, h = status.hello;
  panel("task").textContent = h ? `task: ${h.task} · sim ${h.sim_rate_hz} Hz` +
    (h.accept_input ? "" : " · view only: another device drives") : "";
  panel("state").textContent = s ? `${s.finished ? "finished" : s.recording ? "recording" : "waiting for the clutch"}` +
    ` · clutch ${s.clutch ? "held" : "released"} · gripper ${controller.grip > 0.5 ? "closed" : "open"}` +
    (s.next_segment ? ` · next mark: ${s.next_segment}` : "") : "";
  panel("counters").textContent =
    `frames ${status.framesDrawn} · sent ${status.sent} · scenes ${status.scenesReceived}` +
    (s ? ` · waypoints ${s.waypoints} · dropped ${Object.values(s.messages.rejected).reduce((a, b) => a + b, 0)}` +
      (s.messages.last_error ? ` (last: ${s.messages.last_error})` : "") : "");
  panel("clutch").className = controller.clutch ? "on" : "";
}

// ---- the frame loops: the page's own, and the headset's while in VR ----------------------------------------------
// Above and to the right of the user's place, so that the arm does not hide the table.
const FALLBACK_EYE = [0.65, 1.5, 0.2], FALLBACK_CENTER = [0, 0.72, -0.9];
let last = performance.now();

function windowFrame(now) {
  if (status.xr) return;
  moveWithKeys(Math.min(0.1, (now - last) / 1000));
  last = now;
  send();
  if (status.webgl) {
    const ratio = window.devicePixelRatio || 1;
    const width = Math.floor(canvas.clientWidth * ratio), height = Math.floor(canvas.clientHeight * ratio);
    if (canvas.width !== width || canvas.height !== height) { canvas.width = width; canvas.height = height; }
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, width, height);
    gl.clearColor(0.13, 0.14, 0.17, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    const projection = perspective(0.9, width / Math.max(height, 1), 0.05, 10);
    drawFrame(projection, lookAt(FALLBACK_EYE, FALLBACK_CENTER, [0, 1, 0]));
  }
  updatePanel();
  requestAnimationFrame(windowFrame);
}
requestAnimationFrame(windowFrame);

async function enterVR() {
  const session = await navigator.xr.requestSession("immersive-vr", { requiredFeatures: ["local-floor"] });
  await gl.makeXRCompatible();
  const layer = new XRWebGLLayer(session, gl);
  session.updateRenderState({ baseLayer: layer });
  const space = await session.requestReferenceSpace("local-floor");
  status.xr = true;
  session.addEventListener("end", () => { status.xr = false; requestAnimationFrame(windowFrame); });
  const xrFrame = (time, frame) => {
    session.requestAnimationFrame(xrFrame);
    readXRController(frame, space);
    send();
    const viewer = frame.getViewerPose(space);
    if (!viewer) return;
    gl.bindFramebuffer(gl.FRAMEBUFFER, layer.framebuffer);
    gl.clearColor(0.13, 0.14, 0.17, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    for (const view of viewer.views) {
      const vp = layer.getViewport(view);
      gl.viewport(vp.x, vp.y, vp.width, vp.height);
      drawFrame(view.projectionMatrix, view.transform.inverse.matrix);
    }
  };
  session.requestAnimationFrame(xrFrame);
}

if (navigator.xr && status.webgl) {
  navigator.xr.isSessionSupported("immersive-vr").then((supported) => {
    const button = panel("enter-vr");
    button.hidden = !supported;
    button.addEventListener("click", () => enterVR().catch((error) => fail(`could not enter VR: ${error.message}`)));
  });
}
