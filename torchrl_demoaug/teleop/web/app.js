"use strict";
// The teleop page: sends the controller (a Quest controller in immersive VR, or a virtual one moved with the
// mouse and keys) to the recorder at the display's frame rate, and draws the scene the recorder streams back:
// the model's own geoms (the hello lists them, each scene places them; teleop/geometry.py).
// Plain WebGL 1, no libraries: one mesh per geom, built once, with one directional light.

const status = {
  connected: false, everConnected: false, webgl: false, error: "", xr: false,
  framesDrawn: 0, geomsDrawn: 0, scenesReceived: 0, sent: 0, hello: null, scene: null,
};
window.teleopStatus = status;  // read by the tests and handy in the browser console
window.addEventListener("error", (event) => fail(`page error: ${event.message}`));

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
// translate(p[0..2]) * rotate(p[3..6] = [w, x, y, z], MuJoCo's order), written into out: every draw of a frame
// reuses one matrix rather than allocating its own, less garbage for the collector to pause a headset frame on.
function setPose(out, p) {
  const [x0, y0, z0, w, x, y, z] = p;
  out[0] = 1 - 2 * (y * y + z * z); out[1] = 2 * (x * y + w * z); out[2] = 2 * (x * z - w * y); out[3] = 0;
  out[4] = 2 * (x * y - w * z); out[5] = 1 - 2 * (x * x + z * z); out[6] = 2 * (y * z + w * x); out[7] = 0;
  out[8] = 2 * (x * z + w * y); out[9] = 2 * (y * z - w * x); out[10] = 1 - 2 * (x * x + y * y); out[11] = 0;
  out[12] = x0; out[13] = y0; out[14] = z0; out[15] = 1;
  return out;
}
const IDENTITY = setPose(new Float32Array(16), [0, 0, 0, 1, 0, 0, 0]);

// ---- meshes: triangles [x, y, z, nx, ny, nz, ...] in a geom's own frame, its sizes baked in (MuJoCo's meaning) ----
// A box of half-sizes h: 6 faces x 2 triangles, a normal per face.
function boxMesh(h) {
  const data = [];
  for (let axis = 0; axis < 3; axis++)
    for (const sign of [-1, 1]) {
      const n = [0, 0, 0]; n[axis] = sign;
      const u = [0, 0, 0]; u[(axis + 1) % 3] = 1;
      const v = [0, 0, 0]; v[(axis + 2) % 3] = 1;
      const corner = (a, b) => [0, 1, 2].map((k) => (n[k] + a * u[k] + b * v[k]) * h[k]);
      const quad = sign > 0 ? [[-1, -1], [1, -1], [1, 1], [-1, -1], [1, 1], [-1, 1]]
                            : [[-1, -1], [1, 1], [1, -1], [-1, -1], [-1, 1], [1, 1]];
      for (const [a, b] of quad) data.push(...corner(a, b), ...n);
    }
  return data;
}

// A surface of revolution about z. profile: points [r, z, normal r, normal z] from the bottom up; each pair of
// neighbours makes a band of AROUND quads (none where they coincide: a crease, two normals at one place).
// radii stretches x, y, z afterwards (an ellipsoid from the unit sphere), the normals by the inverse.
const AROUND = 16, QUARTER = 4;  // segments around z, and per quarter circle of a profile
function latheMesh(profile, radii = [1, 1, 1]) {
  const data = [];
  const vertex = ([r, z, nr, nz], angle) => {
    const c = Math.cos(angle), s = Math.sin(angle);
    data.push(r * c * radii[0], r * s * radii[1], z * radii[2],
      ...normalize([nr * c / radii[0], nr * s / radii[1], nz / radii[2]]));
  };
  for (let i = 0; i + 1 < profile.length; i++) {
    const a = profile[i], b = profile[i + 1];
    if (a[0] === b[0] && a[1] === b[1]) continue;
    for (let j = 0; j < AROUND; j++) {
      const t0 = (2 * Math.PI * j) / AROUND, t1 = (2 * Math.PI * (j + 1)) / AROUND;
      // Counter-clockwise seen from outside (back faces are culled); a pole (r = 0) drops its empty triangle.
      if (a[0] > 0) { vertex(a, t0); vertex(a, t1); vertex(b, t1); }
      if (b[0] > 0) { vertex(a, t0); vertex(b, t1); vertex(b, t0); }
    }
  }
  return data;
}
// Profile points on an arc of radius r about [0, zc], from angle `from` to `to` (radians up from the equator).
function arc(r, zc, from, to, steps) {
  const points = [];
  for (let k = 0; k <= steps; k++) {
    const phi = from + ((to - from) * k) / steps;
    const c = Math.abs(Math.cos(phi)) < 1e-9 ? 0 : Math.cos(phi);  // the poles exactly on the axis
    points.push([r * c, zc + r * Math.sin(phi), c, Math.sin(phi)]);
  }
  return points;
}
const MESH_BUILDERS = {
  box: (halfSizes) => boxMesh(halfSizes),
  sphere: ([r]) => latheMesh(arc(1, 0, -Math.PI / 2, Math.PI / 2, 2 * QUARTER), [r, r, r]),
  ellipsoid: (radii) => latheMesh(arc(1, 0, -Math.PI / 2, Math.PI / 2, 2 * QUARTER), radii),
  // Radius r, half-length h of the straight part along z; hemispheres beyond both ends.
  capsule: ([r, h]) => latheMesh([...arc(r, -h, -Math.PI / 2, 0, QUARTER), ...arc(r, h, 0, Math.PI / 2, QUARTER)]),
  cylinder: ([r, h]) => latheMesh([[0, -h, 0, -1], [r, -h, 0, -1], [r, -h, 1, 0], [r, h, 1, 0], [r, h, 0, 1],
    [0, h, 0, 1]]),
};

// ---- WebGL ---------------------------------------------------------------------------------------------
const canvas = document.getElementById("view");
const gl = canvas.getContext("webgl", { xrCompatible: true, antialias: true });
let program = null;
const uniforms = {}, attributes = {};
// The page's own marks, made at set-up: the end-effector target and the controller in the user's hand.
let marks = null;
const TARGET_MARK = 0, CONTROLLER_MARK = 1;
// The model's geoms, made at each hello: their meshes, colours, and which are see-through (drawn last).
let modelGeoms = null;

function fail(message) {
  status.error = message;
  const box = document.getElementById("page-error");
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
  gl.useProgram(program);
  attributes.position = gl.getAttribLocation(program, "aPosition");
  attributes.normal = gl.getAttribLocation(program, "aNormal");
  gl.enableVertexAttribArray(attributes.position);
  gl.enableVertexAttribArray(attributes.normal);
  marks = uploadMeshes([boxMesh([0.006, 0.006, 0.006]), boxMesh([0.015, 0.015, 0.05])]);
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

// One vertex buffer for a list of meshes, and each mesh's range in it: one draw call per mesh.
function uploadMeshes(meshes) {
  const data = [], parts = [];
  for (const mesh of meshes) {
    parts.push({ first: data.length / 6, count: mesh.length / 6 });
    for (const value of mesh) data.push(value);
  }
  const buffer = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
  gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(data), gl.STATIC_DRAW);
  return { buffer, parts };
}

function useMeshes(meshes) {
  gl.bindBuffer(gl.ARRAY_BUFFER, meshes.buffer);
  gl.vertexAttribPointer(attributes.position, 3, gl.FLOAT, false, 24, 0);
  gl.vertexAttribPointer(attributes.normal, 3, gl.FLOAT, false, 24, 12);
}

function drawMesh(part, model, color) {
  gl.uniformMatrix4fv(uniforms.uModel, false, model);
  gl.uniform4fv(uniforms.uColor, color);
  gl.drawArrays(gl.TRIANGLES, part.first, part.count);
}

function buildModelGeoms(geoms) {
  const meshes = geoms.map((geom, k) => {
    const build = MESH_BUILDERS[geom.shape];
    if (!build) throw new Error(`geom ${k} (body ${geom.body}) is a ${geom.shape}, which this page cannot draw`);
    return build(geom.size);
  });
  if (modelGeoms) gl.deleteBuffer(modelGeoms.meshes.buffer);  // a reconnect's hello replaces the last one's
  const indices = geoms.map((_, k) => k);
  modelGeoms = {
    meshes: uploadMeshes(meshes),
    colors: geoms.map((geom) => geom.rgba),
    opaque: indices.filter((k) => geoms[k].rgba[3] >= 1),
    seeThrough: indices.filter((k) => geoms[k].rgba[3] < 1),
  };
}

const YELLOW = [1, 0.85, 0.2, 1];
const modelMatrix = new Float32Array(16);

// Everything of the sim, in sim coordinates (uView carries XR_FROM_SIM): each geom where the sim has it.
function drawSim(scene) {
  const { meshes, colors, opaque, seeThrough } = modelGeoms, poses = scene.geoms;
  useMeshes(meshes);
  for (const k of opaque) drawMesh(meshes.parts[k], setPose(modelMatrix, poses[k]), colors[k]);
  useMeshes(marks);
  const [x, y, z] = scene.target;
  drawMesh(marks.parts[TARGET_MARK], setPose(modelMatrix, [x, y, z, 1, 0, 0, 0]), YELLOW);
  // See-through geoms (the goal markers) last, without hiding what is behind them.
  useMeshes(meshes);
  gl.enable(gl.BLEND);
  gl.depthMask(false);
  for (const k of seeThrough) drawMesh(meshes.parts[k], setPose(modelMatrix, poses[k]), colors[k]);
  gl.depthMask(true);
  gl.disable(gl.BLEND);
  status.geomsDrawn = opaque.length + seeThrough.length;
}

function drawFrame(projection, view) {
  gl.uniformMatrix4fv(uniforms.uProjection, false, projection);
  gl.uniformMatrix4fv(uniforms.uFrame, false, XR_FROM_SIM);
  if (modelGeoms && status.scene) {
    gl.uniformMatrix4fv(uniforms.uView, false, multiply(view, XR_FROM_SIM));
    drawSim(status.scene);
  }
  if (status.xr) {  // the controller in the user's hand (in the page's frame), orange while the clutch is held
    gl.uniformMatrix4fv(uniforms.uFrame, false, IDENTITY);
    gl.uniformMatrix4fv(uniforms.uView, false, view);
    const [px, py, pz] = controller.pos, [qx, qy, qz, qw] = controller.quat;
    const color = controller.clutch ? [1, 0.55, 0.1, 1] : [0.3, 0.8, 1, 1];
    useMeshes(marks);
    drawMesh(marks.parts[CONTROLLER_MARK], setPose(modelMatrix, [px, py, pz, qw, qx, qy, qz]), color);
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
    if (message.type === "hello") {
      status.hello = message;
      if (status.webgl) {
        try { buildModelGeoms(message.geoms); } catch (error) { fail(`the scene cannot be drawn: ${error.message}`); }
      }
    }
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
  panel("task").textContent = h ? `task: ${h.task} · sim ${h.sim_rate_hz} Hz · ${h.geoms.length} geoms` +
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
