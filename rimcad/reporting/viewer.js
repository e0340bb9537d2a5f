// rimcad's assembly viewer: plain WebGL 1, no library. The triangles come embedded in the page
// (base64, from the build's GLB), so it runs from a file:// page with no network.
// Drag to orbit, wheel to zoom, double-click to reset. When the first frame is drawn, the
// canvas's data-state is "drawn" and data-drawn-pixels counts the pixels the mesh covers.
(function () {
  "use strict";
  var canvas = document.getElementById("viewer");
  function fail(message) {
    canvas.setAttribute("data-state", "error");
    canvas.setAttribute("data-error", message);
    throw new Error(message);
  }
  var gl = canvas.getContext("webgl", {preserveDrawingBuffer: true, antialias: true}) ||
           canvas.getContext("experimental-webgl", {preserveDrawingBuffer: true});
  if (!gl) { fail("no WebGL context"); }

  function bytes(id) {
    var text = document.getElementById(id).textContent.replace(/\s+/g, "");
    var raw = atob(text), out = new Uint8Array(raw.length);
    for (var i = 0; i < raw.length; i++) { out[i] = raw.charCodeAt(i); }
    return out.buffer;
  }
  var parts = JSON.parse(document.getElementById("mesh-parts").textContent);
  var positions = new Float32Array(bytes("mesh-positions"));  // mm, indexed by the triangles
  var triangles = new Uint32Array(bytes("mesh-triangles"));

  // Flat shading: every triangle gets its own three vertices and its face normal.
  var n = triangles.length;
  var STRIDE = 10;  // x y z, nx ny nz, r g b a
  var vertex = new Float32Array(n * STRIDE);
  // The page lists the opaque parts first, then the translucent skins: drawn in that order,
  // the skins blend over the skeleton behind them.
  var opaque = 0;
  parts.forEach(function (part) { if (part.alpha >= 1) { opaque = Math.max(opaque, part.first + part.count); } });
  var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  parts.forEach(function (part) {
    for (var t = part.first; t < part.first + part.count; t += 3) {
      var a = triangles[t] * 3, b = triangles[t + 1] * 3, c = triangles[t + 2] * 3;
      var ux = positions[b] - positions[a], uy = positions[b + 1] - positions[a + 1], uz = positions[b + 2] - positions[a + 2];
      var vx = positions[c] - positions[a], vy = positions[c + 1] - positions[a + 1], vz = positions[c + 2] - positions[a + 2];
      var nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
      var len = Math.sqrt(nx * nx + ny * ny + nz * nz) || 1;
      [a, b, c].forEach(function (p, k) {
        var o = (t + k) * STRIDE;
        for (var d = 0; d < 3; d++) {
          vertex[o + d] = positions[p + d];
          lo[d] = Math.min(lo[d], positions[p + d]);
          hi[d] = Math.max(hi[d], positions[p + d]);
        }
        vertex[o + 3] = nx / len; vertex[o + 4] = ny / len; vertex[o + 5] = nz / len;
        vertex[o + 6] = part.colour[0] / 255; vertex[o + 7] = part.colour[1] / 255; vertex[o + 8] = part.colour[2] / 255;
        vertex[o + 9] = part.alpha;
      });
    }
  });
  var centre = [0, 1, 2].map(function (d) { return (lo[d] + hi[d]) / 2; });
  var radius = Math.sqrt([0, 1, 2].reduce(function (s, d) { return s + Math.pow(hi[d] - lo[d], 2); }, 0)) / 2;

  function shader(type, source) {
    var s = gl.createShader(type);
    gl.shaderSource(s, source);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) { fail("shader: " + gl.getShaderInfoLog(s)); }
    return s;
  }
  var program = gl.createProgram();
  gl.attachShader(program, shader(gl.VERTEX_SHADER,
    "attribute vec3 position; attribute vec3 normal; attribute vec4 colour;" +
    "uniform mat4 view; uniform mat4 projection; varying vec3 v_normal; varying vec4 v_colour;" +
    "void main() { v_normal = (view * vec4(normal, 0.0)).xyz; v_colour = colour;" +
    "  gl_Position = projection * view * vec4(position, 1.0); }"));
  gl.attachShader(program, shader(gl.FRAGMENT_SHADER,
    "precision mediump float; varying vec3 v_normal; varying vec4 v_colour;" +
    "void main() { vec3 light = normalize(vec3(-0.35, 0.55, 0.76));" +
    "  float lit = 0.38 + 0.62 * abs(dot(normalize(v_normal), light));" +
    "  gl_FragColor = vec4(v_colour.rgb * lit, v_colour.a); }"));
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) { fail("link: " + gl.getProgramInfoLog(program)); }
  gl.useProgram(program);
  var buffer = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
  gl.bufferData(gl.ARRAY_BUFFER, vertex, gl.STATIC_DRAW);
  [["position", 0, 3], ["normal", 3, 3], ["colour", 6, 4]].forEach(function (a) {
    var loc = gl.getAttribLocation(program, a[0]);
    gl.enableVertexAttribArray(loc);
    gl.vertexAttribPointer(loc, a[2], gl.FLOAT, false, STRIDE * 4, a[1] * 4);
  });
  var uView = gl.getUniformLocation(program, "view");
  var uProjection = gl.getUniformLocation(program, "projection");
  gl.enable(gl.DEPTH_TEST);

  // The camera orbits the assembly's centre: azimuth about the hand's x (distal) axis, so the
  // fingers point up the screen; it starts looking at the palm.
  var home = {azimuth: 90, elevation: 0, distance: 2.6 * radius};
  var cam = {azimuth: home.azimuth, elevation: home.elevation, distance: home.distance};
  function matrices() {
    var a = cam.azimuth * Math.PI / 180, e = cam.elevation * Math.PI / 180;
    // Eye direction in the hand frame: up is +x (distal), the orbit is in the y-z plane.
    var eye = [Math.sin(e), Math.cos(e) * Math.sin(a), Math.cos(e) * Math.cos(a)];
    var up = [1, 0, 0];
    var f = eye.map(function (v) { return -v; });  // forward: toward the centre
    var s = [f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]];
    var sl = Math.hypot(s[0], s[1], s[2]);
    if (sl < 1e-6) { s = [0, 1, 0]; sl = 1; }
    s = s.map(function (v) { return v / sl; });
    var u = [s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2], s[0] * f[1] - s[1] * f[0]];
    var p = centre.map(function (c, d) { return c + eye[d] * cam.distance; });
    var dot = function (x, y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
    var view = new Float32Array([s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0,
                                 -dot(s, p), -dot(u, p), dot(f, p), 1]);
    var near = Math.max(cam.distance - 2 * radius, 1), far = cam.distance + 2 * radius;
    var k = 1 / Math.tan(20 * Math.PI / 180), aspect = canvas.width / canvas.height;
    var projection = new Float32Array([k / aspect, 0, 0, 0, 0, k, 0, 0, 0, 0, (far + near) / (near - far), -1,
                                       0, 0, 2 * far * near / (near - far), 0]);
    return [view, projection];
  }
  function draw() {
    var m = matrices();
    gl.viewport(0, 0, canvas.width, canvas.height);
    gl.clearColor(1, 1, 1, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.uniformMatrix4fv(uView, false, m[0]);
    gl.uniformMatrix4fv(uProjection, false, m[1]);
    gl.disable(gl.BLEND);
    gl.disable(gl.CULL_FACE);
    gl.depthMask(true);
    gl.drawArrays(gl.TRIANGLES, 0, opaque);
    if (n > opaque) {
      // The skins: blended, tested against the skeleton's depth but not writing their own,
      // and only their outer faces (closed, outward-wound meshes), so one layer tints.
      gl.enable(gl.BLEND);
      gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
      gl.enable(gl.CULL_FACE);
      gl.cullFace(gl.BACK);
      gl.depthMask(false);
      gl.drawArrays(gl.TRIANGLES, opaque, n - opaque);
      gl.depthMask(true);
    }
  }
  draw();
  gl.finish();
  var pixels = new Uint8Array(canvas.width * canvas.height * 4), covered = 0;
  gl.readPixels(0, 0, canvas.width, canvas.height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  for (var i = 0; i < pixels.length; i += 4) {
    if (pixels[i] < 250 || pixels[i + 1] < 250 || pixels[i + 2] < 250) { covered++; }
  }
  var error = gl.getError();
  if (error !== gl.NO_ERROR) { fail("WebGL error " + error); }
  canvas.setAttribute("data-triangles", String(n / 3));
  canvas.setAttribute("data-drawn-pixels", String(covered));
  canvas.setAttribute("data-state", covered > 0 ? "drawn" : "empty");

  var drag = null;
  canvas.addEventListener("mousedown", function (ev) { drag = [ev.clientX, ev.clientY]; });
  window.addEventListener("mouseup", function () { drag = null; });
  window.addEventListener("mousemove", function (ev) {
    if (!drag) { return; }
    cam.azimuth -= (ev.clientX - drag[0]) * 0.5;
    cam.elevation = Math.max(-89, Math.min(89, cam.elevation + (ev.clientY - drag[1]) * 0.5));
    drag = [ev.clientX, ev.clientY];
    draw();
  });
  canvas.addEventListener("wheel", function (ev) {
    ev.preventDefault();
    cam.distance = Math.max(0.5 * radius, Math.min(10 * radius, cam.distance * Math.exp(ev.deltaY * 0.001)));
    draw();
  }, {passive: false});
  canvas.addEventListener("dblclick", function () {
    cam.azimuth = home.azimuth; cam.elevation = home.elevation; cam.distance = home.distance;
    draw();
  });
})();
