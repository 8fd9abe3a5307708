"use strict";
// armcheck's WebGL2 renderer: shaded triangles (flat normals, two-sided
// light), coloured lines, and the unit box, cylinder and sphere. Matrices
// are 4×4 column-major arrays, as WebGL takes them.

const M4 = {
  mul(a, b) {
    const o = new Array(16);
    for (let c = 0; c < 4; c++) {
      for (let r = 0; r < 4; r++) {
        let s = 0;
        for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
        o[c * 4 + r] = s;
      }
    }
    return o;
  },
  perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2);
    const nf = 1 / (near - far);
    return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0];
  },
  lookAt(eye, target, up) {
    const z = V3.norm(V3.sub(eye, target));
    const x = V3.norm(V3.cross(up, z));
    const y = V3.cross(z, x);
    return [x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0,
      -V3.dot(x, eye), -V3.dot(y, eye), -V3.dot(z, eye), 1];
  },
  // The pose [x, y, z, qx, qy, qz, qw] with its axes scaled by s.
  pose(p, s) {
    const r = Q.matrix(p.slice(3, 7));
    s = s || [1, 1, 1];
    return [r[0] * s[0], r[3] * s[0], r[6] * s[0], 0, r[1] * s[1], r[4] * s[1], r[7] * s[1], 0,
      r[2] * s[2], r[5] * s[2], r[8] * s[2], 0, p[0], p[1], p[2], 1];
  },
  point(m, p) {
    return [0, 1, 2].map((r) => m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r]);
  },
};

const V3 = {
  sub: (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]],
  add: (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]],
  scale: (a, s) => [a[0] * s, a[1] * s, a[2] * s],
  dot: (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2],
  cross: (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]],
  norm(a) {
    const l = Math.hypot(a[0], a[1], a[2]) || 1;
    return [a[0] / l, a[1] / l, a[2] / l];
  },
};

const Q = {
  // Rows of the rotation matrix of [qx, qy, qz, qw].
  matrix([x, y, z, w]) {
    return [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
      2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
      2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)];
  },
  // The pose a ∘ b (both [x, y, z, qx, qy, qz, qw]).
  compose(a, b) {
    const [ax, ay, az, aw] = a.slice(3, 7);
    const [bx, by, bz, bw] = b.slice(3, 7);
    const t = M4.point(M4.pose(a), b);
    return [t[0], t[1], t[2],
      aw * bx + ax * bw + ay * bz - az * by,
      aw * by - ax * bz + ay * bw + az * bx,
      aw * bz + ax * by - ay * bx + az * bw,
      aw * bw - ax * bx - ay * by - az * bz];
  },
};

const SHADED_VS = `#version 300 es
layout(location = 0) in vec3 p; layout(location = 1) in vec3 n;
uniform mat4 vp; uniform mat4 model;
out vec3 wn;
void main() { wn = mat3(model) * n; gl_Position = vp * model * vec4(p, 1.0); }`;
const SHADED_FS = `#version 300 es
precision highp float;
uniform vec4 color; in vec3 wn; out vec4 o;
void main() {
  float l = 0.45 + 0.55 * abs(dot(normalize(wn), normalize(vec3(0.35, 0.25, 0.9))));
  o = vec4(color.rgb * l, color.a);
}`;
const LINE_VS = `#version 300 es
layout(location = 0) in vec3 p; layout(location = 1) in vec3 c; uniform mat4 vp; out vec3 vc;
void main() { vc = c; gl_Position = vp * vec4(p, 1.0); }`;
const LINE_FS = `#version 300 es
precision highp float;
in vec3 vc; out vec4 o;
void main() { o = vec4(vc, 1.0); }`;

class Renderer {
  // `stages` gets the times (ms) at which the context and the programs were made.
  constructor(canvas, stages) {
    const gl = canvas.getContext("webgl2", { antialias: true, preserveDrawingBuffer: true });
    if (!gl) throw new Error("this browser has no WebGL2");
    stages.context = performance.now();
    this.gl = gl;
    this.canvas = canvas;
    this.shaded = this.program(SHADED_VS, SHADED_FS);
    this.lines = this.program(LINE_VS, LINE_FS);
    stages.programs = performance.now();
    this.lineBuffer = gl.createBuffer();
    this.lineVao = gl.createVertexArray();
    gl.bindVertexArray(this.lineVao);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.lineBuffer);
    this.attributes();
    this.unit = { box: this.box(), cylinder: this.cylinder(24), sphere: this.sphere(12, 24) };
  }

  // One status query, after linking (each query waits for the GPU process).
  program(vs, fs) {
    const gl = this.gl;
    const p = gl.createProgram();
    const shaders = [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]].map(([kind, src]) => {
      const s = gl.createShader(kind);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      gl.attachShader(p, s);
      return s;
    });
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) {
      throw new Error(shaders.map((s) => gl.getShaderInfoLog(s)).join("\n") + gl.getProgramInfoLog(p));
    }
    const u = (name) => gl.getUniformLocation(p, name);
    return { p, vp: u("vp"), model: u("model"), color: u("color") };
  }

  // The bound buffer as both programs read it: locations 0 and 1, three floats each, interleaved.
  attributes() {
    const gl = this.gl;
    for (const at of [0, 1]) {
      gl.enableVertexAttribArray(at);
      gl.vertexAttribPointer(at, 3, gl.FLOAT, false, 24, 12 * at);
    }
  }

  // A triangle mesh (vertices xyz, triangles as index triples) with flat normals.
  mesh(vertices, indices) {
    const gl = this.gl;
    const out = new Float32Array(indices.length * 6);
    for (let t = 0; t < indices.length; t += 3) {
      for (let k = 0; k < 3; k++) {
        const i = indices[t + k] * 3;
        for (let c = 0; c < 3; c++) out[(t + k) * 6 + c] = vertices[i + c];
      }
      const o = t * 6;
      const n = V3.norm(V3.cross(
        [out[o + 6] - out[o], out[o + 7] - out[o + 1], out[o + 8] - out[o + 2]],
        [out[o + 12] - out[o], out[o + 13] - out[o + 1], out[o + 14] - out[o + 2]]));
      for (let k = 0; k < 3; k++) out.set(n, o + 6 * k + 3);
    }
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    gl.bindBuffer(gl.ARRAY_BUFFER, gl.createBuffer());
    gl.bufferData(gl.ARRAY_BUFFER, out, gl.STATIC_DRAW);
    this.attributes();
    return { vao, count: indices.length };
  }

  // The cube [-½, ½]³.
  box() {
    const v = [];
    const idx = [];
    for (let axis = 0; axis < 3; axis++) {
      for (const side of [-0.5, 0.5]) {
        const base = v.length / 3;
        const [u, w] = [(axis + 1) % 3, (axis + 2) % 3];
        for (const [a, b] of [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]) {
          const p = [0, 0, 0];
          p[axis] = side;
          p[u] = a;
          p[w] = b;
          v.push(...p);
        }
        idx.push(base, base + 1, base + 2, base, base + 2, base + 3);
      }
    }
    return this.mesh(v, idx);
  }

  // Radius 1, length 1, along z, centred.
  cylinder(n) {
    const v = [0, 0, -0.5, 0, 0, 0.5];
    const idx = [];
    for (let k = 0; k < n; k++) {
      const a = (2 * Math.PI * k) / n;
      v.push(Math.cos(a), Math.sin(a), -0.5, Math.cos(a), Math.sin(a), 0.5);
    }
    for (let k = 0; k < n; k++) {
      const [a, b] = [2 + 2 * k, 2 + 2 * ((k + 1) % n)];
      idx.push(a, b, b + 1, a, b + 1, a + 1, 0, b, a, 1, a + 1, b + 1);
    }
    return this.mesh(v, idx);
  }

  // Radius 1, latitude-longitude.
  sphere(rings, segments) {
    const v = [];
    const idx = [];
    for (let i = 0; i <= rings; i++) {
      const th = (Math.PI * i) / rings;
      for (let j = 0; j <= segments; j++) {
        const ph = (2 * Math.PI * j) / segments;
        v.push(Math.sin(th) * Math.cos(ph), Math.sin(th) * Math.sin(ph), Math.cos(th));
      }
    }
    const at = (i, j) => i * (segments + 1) + j;
    for (let i = 0; i < rings; i++) {
      for (let j = 0; j < segments; j++) {
        if (i > 0) idx.push(at(i, j), at(i + 1, j), at(i, j + 1));
        if (i < rings - 1) idx.push(at(i, j + 1), at(i + 1, j), at(i + 1, j + 1));
      }
    }
    return this.mesh(v, idx);
  }

  // Draws `items` ({geo, model, color, overlay}) and `lines` (xyz rgb per
  // vertex) as seen through view-projection `vp`: opaque first, then
  // translucent without depth writes, then overlays without a depth test.
  draw(vp, items, lines) {
    const gl = this.gl;
    gl.viewport(0, 0, this.canvas.width, this.canvas.height);
    gl.clearColor(0.97, 0.97, 0.96, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    gl.useProgram(this.lines.p);
    gl.uniformMatrix4fv(this.lines.vp, false, vp);
    gl.bindVertexArray(this.lineVao);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.lineBuffer);
    gl.bufferData(gl.ARRAY_BUFFER, lines, gl.DYNAMIC_DRAW);
    gl.drawArrays(gl.LINES, 0, lines.length / 6);
    gl.useProgram(this.shaded.p);
    gl.uniformMatrix4fv(this.shaded.vp, false, vp);
    const pass = (list) => {
      for (const it of list) {
        gl.uniformMatrix4fv(this.shaded.model, false, it.model);
        gl.uniform4fv(this.shaded.color, it.color);
        gl.bindVertexArray(it.geo.vao);
        gl.drawArrays(gl.TRIANGLES, 0, it.geo.count);
      }
    };
    pass(items.filter((it) => it.color[3] >= 1 && !it.overlay));
    gl.depthMask(false);
    pass(items.filter((it) => it.color[3] < 1 && !it.overlay));
    gl.disable(gl.DEPTH_TEST);
    pass(items.filter((it) => it.overlay));
    gl.depthMask(true);
  }
}
