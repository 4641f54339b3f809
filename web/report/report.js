/* cpmsim HTML report: builds the page from the data embedded by src/output/report.cpp (schema
 * "cpmsim-report/2", "cpmsim-workspace-report/1" for workspace --report, or
 * "cpmsim-design-report/1" for design --report, whose SVG plots and the chosen design's workspace
 * slices, drawn by the workspace page's own code, need neither library) with uPlot
 * (plots) and three.js (3D views). Works from file:// without
 * network. window.cpmsimReport exposes the data, the plots and the 3D views (the tests read it). */
(function () {
  'use strict';

  // ---- embedded columns ------------------------------------------------------------------------
  // The numeric columns arrive as {type, n, base64} (format in include/cpmsim/output/report.hpp,
  // report_data): "float64" raw little-endian doubles (the times, exact), "float32-delta2" the
  // other columns rounded to float32 as second differences of order-preserving integer keys,
  // zigzag LEB128 varints. Both decode to plain arrays of numbers, NaN as null.

  function base64Bytes(text) {
    const bin = atob(text);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return bytes;
  }

  function decodeFloat64(bytes, n) {
    if (bytes.length !== 8 * n) throw new Error(`float64 column: ${bytes.length} bytes for ${n} values`);
    const view = new DataView(bytes.buffer);
    const out = new Array(n);
    for (let k = 0; k < n; k++) {
      const v = view.getFloat64(8 * k, true);
      out[k] = Number.isNaN(v) ? null : v;
    }
    return out;
  }

  function decodeFloat32Delta2(bytes, n) {
    const f = new Float32Array(1);
    const bits = new Uint32Array(f.buffer);
    const out = new Array(n);
    let pos = 0;
    let key = 0; // key[k-1], as int32
    let slope = 0; // key[k-1] - key[k-2]
    for (let k = 0; k < n; k++) {
      let z = 0;
      let scale = 1;
      let b;
      do {
        if (pos >= bytes.length) throw new Error(`float32-delta2 column: ends after ${k} of ${n} values`);
        b = bytes[pos++];
        z += (b & 0x7f) * scale;
        scale *= 128;
      } while (b & 0x80);
      const d2 = (z >>> 1) ^ -(z & 1);
      slope = (slope + d2) | 0;
      key = (key + slope) | 0;
      bits[0] = key < 0 ? ~key | 0x80000000 : key;
      out[k] = Number.isNaN(f[0]) ? null : f[0];
    }
    if (pos !== bytes.length) throw new Error(`float32-delta2 column: ${bytes.length - pos} bytes left after ${n} values`);
    return out;
  }

  const DECODERS = { float64: decodeFloat64, 'float32-delta2': decodeFloat32Delta2 };

  // A copy of the embedded data with every column decoded.
  function decodeColumns(v) {
    if (Array.isArray(v)) return v.map(decodeColumns);
    if (v === null || typeof v !== 'object') return v;
    if (typeof v.base64 === 'string' && DECODERS[v.type]) return DECODERS[v.type](base64Bytes(v.base64), v.n);
    const out = {};
    for (const [k, x] of Object.entries(v)) out[k] = decodeColumns(x);
    return out;
  }

  // window.cpmsimReport.data: the embedded data with its columns as arrays (schema
  // "cpmsim-report/2").
  // window.cpmsimReport.decodeColumn(column): the values of one column object.
  const R = (window.cpmsimReport = { ready: false, plots: {}, plotBoxes: {}, data: null, decodeColumn: decodeColumns });
  const D = decodeColumns(JSON.parse(document.getElementById('cpmsim-data').textContent));
  R.data = D;

  const AXES = ['x', 'y', 'z'];
  const AXIS_COLORS = ['#1d4ed8', '#dc2626', '#059669'];
  const NORM_COLOR = '#111827';
  // 12 colours, pairwise at least 60 apart in RGB (test/output/report_test.cpp): a run each up to 12.
  const RUN_COLORS = ['#7c3aed', '#0891b2', '#d97706', '#db2777', '#4d7c0f', '#475569', '#b91c1c', '#1e40af',
    '#10b981', '#eab308', '#78350f', '#e879f9'];
  const LIMB_COLORS = [0x1d4ed8, 0xea580c, 0x059669];
  const CONTROLLER_TITLES = {
    pd: 'PD (eq. 40)',
    pd_gravity: 'PD + gravity compensation (eq. 41)',
    pd_feedforward: 'PD + dynamics feedforward (eq. 42)',
    computed_torque: 'Computed torque (eq. 43)',
    adaptive: 'Adaptive computed torque (Slotine-Li)',
    sliding_mode: 'Sliding mode (boundary layer)',
    anfis_pd: 'ANFIS feedforward + PD',
  };
  const PLOT_HEIGHT = 290;

  // ---- small helpers --------------------------------------------------------------------------

  // An SVG element with its attributes (the histograms).
  function svgEl(tag, attrs) {
    const e = document.createElementNS('http://www.w3.org/2000/svg', tag);
    for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
    return e;
  }

  function el(tag, attrs, ...children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v == null) continue;
      if (k === 'class') e.className = v;
      else if (k === 'text') e.textContent = v;
      else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
      else e.setAttribute(k, v);
    }
    for (const c of children) {
      if (c == null) continue;
      e.append(c instanceof Node ? c : document.createTextNode(String(c)));
    }
    return e;
  }

  // Number with `sig` significant digits; exponent form for very small or large magnitudes.
  function fmt(v, sig = 4) {
    if (v == null || !Number.isFinite(v)) return '–';
    if (v === 0) return '0';
    const a = Math.abs(v);
    if (a < 1e-3 || a >= 1e6) return v.toExponential(sig - 1);
    return String(Number(v.toPrecision(sig)));
  }

  function fmtGain(v) {
    return String(Number(v.toFixed(2)));
  }

  function fmtVecGain(v) {
    if (v[0] === v[1] && v[1] === v[2]) return fmtGain(v[0]);
    return '(' + v.map(fmtGain).join(', ') + ')';
  }

  function runTitle(run) {
    const t = CONTROLLER_TITLES[run.controller] || run.controller;
    return run.label === run.controller ? t : run.label + ': ' + t;
  }

  function runColor(i) {
    return RUN_COLORS[i % RUN_COLORS.length];
  }

  function runId(i) {
    return D.runs[i].label;
  }

  function norm3(a, b, c) {
    return a.map((_, k) => Math.hypot(a[k], b[k], c[k]));
  }

  // Tick labels for linear axes: plain numbers, or exponent form for small/large magnitudes
  // with as many digits as the tick spacing needs.
  function linearTicks(u, splits) {
    const m = Math.max(...splits.map(Math.abs));
    if (m === 0 || !Number.isFinite(m)) return splits.map(String);
    const incr = splits.length > 1 ? Math.abs(splits[1] - splits[0]) : m;
    if (m < 1e-2 || m >= 1e5) {
      const d = Math.max(0, Math.min(6, Math.floor(Math.log10(m)) - Math.floor(Math.log10(incr))));
      return splits.map((v) => (v === 0 ? '0' : v.toExponential(d)));
    }
    return splits.map((v) => String(Number(v.toPrecision(6))));
  }

  // Tick labels for log axes: the powers of ten (all ticks when fewer than two are).
  function logTicks(u, splits) {
    const isPow = (v) => {
      const p = Math.log10(v);
      return Math.abs(p - Math.round(p)) < 1e-9;
    };
    const pows = splits.filter(isPow).length;
    return splits.map((v) => (pows >= 2 ? (isPow(v) ? '1e' + Math.round(Math.log10(v)) : '') : v.toExponential(1)));
  }

  // Ticks of log axes at powers of ten only (every n-th decade when there are many).
  function logSplits(u, axisIdx, min, max) {
    const lo = Math.ceil(Math.log10(min) - 1e-9);
    const hi = Math.floor(Math.log10(max) + 1e-9);
    const every = Math.max(1, Math.ceil((hi - lo + 1) / 8));
    const out = [];
    for (let p = lo; p <= hi; p++) if ((p - lo) % every === 0) out.push(Math.pow(10, p));
    return out.length >= 2 ? out : [min, max];
  }

  function axisSize(u, values) {
    if (!values) return 50;
    const w = Math.max(0, ...values.map((v) => (v == null ? 0 : String(v).length)));
    return Math.max(44, 14 + 7.2 * w);
  }

  // ---- time plots (uPlot) ---------------------------------------------------------------------

  // A time plot that can switch between signed values on a linear axis and magnitudes on a log
  // axis (zeros left out). `spec`: {id, title, yLabel, t, series: [{label, values, color, dash,
  // width}], band (±limit drawn), log (initial), logToggle, syncKey}.
  class PlotBox {
    constructor(parent, spec) {
      this.spec = spec;
      this.log = !!spec.log;
      this.box = el('div', { class: 'plot-box', 'data-plot': spec.id });
      const head = el('div', { class: 'plot-head' }, el('span', { class: 'plot-title', text: spec.title }));
      if (spec.logToggle) {
        const cb = el('input', { type: 'checkbox', 'data-log-toggle': spec.id });
        cb.checked = this.log;
        cb.addEventListener('change', () => this.setLog(cb.checked));
        this.checkbox = cb;
        head.append(el('label', { class: 'toggle' }, cb, ' log scale (magnitudes)'));
      }
      this.host = el('div', { class: 'plot-host' });
      this.box.append(head, this.host);
      parent.append(this.box);
      R.plotBoxes[spec.id] = this;
    }

    build() {
      if (this.u) this.u.destroy();
      const spec = this.spec;
      const log = this.log;
      const data = [spec.t];
      for (const s of spec.series) {
        data.push(log ? s.values.map((v) => (v == null || v === 0 ? null : Math.abs(v))) : s.values);
      }
      const band = spec.band;
      const yScale = log
        ? { distr: 3, log: 10 }
        : {
            range: (u, min, max) => {
              let lo = min;
              let hi = max;
              if (band != null) {
                lo = Math.min(lo, -band);
                hi = Math.max(hi, band);
              }
              if (lo == null || hi == null) return [-1, 1];
              return uPlot.rangeNum(lo, hi, 0.08, true);
            },
          };
      const opts = {
        width: Math.max(300, this.host.clientWidth),
        height: spec.height || PLOT_HEIGHT,
        scales: { x: { time: false }, y: yScale },
        axes: [
          { label: 't [s]', labelSize: 18, size: 36 },
          {
            label: log ? spec.yLogLabel || '|' + spec.yLabel + '|' : spec.yLabel,
            labelSize: 18,
            size: axisSize,
            values: log ? logTicks : linearTicks,
            splits: log ? logSplits : undefined,
          },
        ],
        series: [
          { label: 't [s]', value: (u, v) => (v == null ? '–' : v.toFixed(3)) },
          ...spec.series.map((s) => ({
            label: log && !s.isNorm ? '|' + s.label + '|' : s.label,
            stroke: s.color,
            width: s.width || 1.5,
            dash: s.dash,
            pxAlign: 0,
            points: { show: false },
            value: (u, v) => fmt(v, 5),
          })),
        ],
        cursor: {
          drag: { x: true, y: true, uni: 40 },
          sync: spec.syncKey ? { key: spec.syncKey } : undefined,
        },
        legend: { live: true },
        hooks: band != null && !log ? { drawClear: [(u) => drawBand(u, band)] } : {},
      };
      this.u = new uPlot(opts, data, this.host);
      R.plots[spec.id] = this.u;
      if (!this.observer) {
        this.observer = new ResizeObserver(() => {
          const w = Math.max(300, this.host.clientWidth);
          if (this.u && Math.abs(w - this.u.width) > 1) this.u.setSize({ width: w, height: this.u.height });
        });
        this.observer.observe(this.host);
      }
      return this;
    }

    setLog(on) {
      this.log = on;
      if (this.checkbox) this.checkbox.checked = on;
      this.build();
    }
  }

  // Shades the forces beyond ±limit and marks the limit with dashed lines.
  function drawBand(u, limit) {
    const ctx = u.ctx;
    const { left, top, width, height } = u.bbox;
    const yHi = u.valToPos(limit, 'y', true);
    const yLo = u.valToPos(-limit, 'y', true);
    const px = devicePixelRatio || 1;
    ctx.save();
    ctx.beginPath();
    ctx.rect(left, top, width, height);
    ctx.clip();
    ctx.fillStyle = 'rgba(220, 38, 38, 0.08)';
    if (yHi > top) ctx.fillRect(left, top, width, yHi - top);
    if (yLo < top + height) ctx.fillRect(left, yLo, width, top + height - yLo);
    ctx.fillStyle = 'rgba(5, 150, 105, 0.05)';
    ctx.fillRect(left, Math.max(top, yHi), width, Math.min(top + height, yLo) - Math.max(top, yHi));
    ctx.strokeStyle = '#b91c1c';
    ctx.lineWidth = 1.2 * px;
    ctx.setLineDash([6 * px, 4 * px]);
    for (const y of [yHi, yLo]) {
      ctx.beginPath();
      ctx.moveTo(left, y);
      ctx.lineTo(left + width, y);
      ctx.stroke();
    }
    ctx.setLineDash([]);
    ctx.fillStyle = '#b91c1c';
    ctx.font = `${12 * px}px system-ui, sans-serif`;
    ctx.textAlign = 'right';
    ctx.fillText(`+${fmt(limit)} N limit`, left + width - 6 * px, yHi - 4 * px);
    ctx.fillText(`−${fmt(limit)} N limit`, left + width - 6 * px, yLo + 14 * px);
    ctx.restore();
  }

  // Components x, y, z of a trace quantity, and its norm first so that it is drawn under them.
  function xyzSeries(trace, prefix, unit, withNorm, normLabel) {
    const series = AXES.map((a, i) => ({
      label: `${prefix}_${a} [${unit}]`,
      values: trace[`${prefix}_${a}`],
      color: AXIS_COLORS[i],
    }));
    if (withNorm) {
      series.unshift({
        label: `${normLabel} [${unit}]`,
        values: norm3(trace[`${prefix}_x`], trace[`${prefix}_y`], trace[`${prefix}_z`]),
        color: NORM_COLOR,
        width: 3,
        isNorm: true,
      });
    }
    return series;
  }

  // ---- top view of the path (uPlot in x-y mode) ------------------------------------------------

  function xyPaths(u, sidx) {
    const [xs, ys] = u.data[sidx];
    const p = new Path2D();
    for (let i = 0; i < xs.length; i++) {
      const X = u.valToPos(xs[i], 'x', true);
      const Y = u.valToPos(ys[i], 'y', true);
      if (i === 0) p.moveTo(X, Y);
      else p.lineTo(X, Y);
    }
    return { stroke: p, fill: null, clip: null, band: null, gaps: null, flags: 0 };
  }

  // Path of run i shown with its deviation from the desired path multiplied by `gain`.
  function shownPath(i, gain) {
    const tr = D.runs[i].trace;
    if (gain === 1) return [tr.x, tr.y, tr.z];
    return AXES.map((a) => tr[a].map((v, k) => v + tr['e_' + a][k] * (1 - gain)));
  }

  class TopView {
    constructor(parent) {
      this.gain = 1;
      this.box = el('div', { class: 'plot-box', 'data-plot': 'top_view' });
      this.box.append(
        el('div', { class: 'plot-head' }, el('span', { class: 'plot-title', text: 'Top view: y against x' })),
      );
      this.host = el('div', { class: 'plot-host' });
      this.box.append(this.host);
      const legend = el('div', { class: 'legend' });
      legend.append(el('span', {}, el('span', { class: 'swatch', style: 'background:#6b7280' }), 'desired'));
      D.runs.forEach((r, i) =>
        legend.append(el('span', {}, el('span', { class: 'swatch', style: `background:${runColor(i)}` }), r.label)),
      );
      this.box.append(legend);
      parent.append(this.box);
      R.plotBoxes.top_view = this;
    }

    // Equal scales on x and y: one span for both, widened to the plot's aspect ratio.
    ranges(u) {
      const xs = [];
      const ys = [];
      for (const d of u.data.slice(1)) {
        xs.push(Math.min(...d[0]), Math.max(...d[0]));
        ys.push(Math.min(...d[1]), Math.max(...d[1]));
      }
      const cx = (Math.min(...xs) + Math.max(...xs)) / 2;
      const cy = (Math.min(...ys) + Math.max(...ys)) / 2;
      let hx = Math.max((Math.max(...xs) - Math.min(...xs)) / 2, 1e-6) * 1.08;
      let hy = Math.max((Math.max(...ys) - Math.min(...ys)) / 2, 1e-6) * 1.08;
      const w = u.bbox && u.bbox.width > 0 ? u.bbox.width : 1;
      const h = u.bbox && u.bbox.height > 0 ? u.bbox.height : 1;
      const perPx = Math.max(hx / w, hy / h);
      hx = perPx * w;
      hy = perPx * h;
      return { x: [cx - hx, cx + hx], y: [cy - hy, cy + hy] };
    }

    build() {
      if (this.u) this.u.destroy();
      const data = [null, [D.desired.x_d, D.desired.y_d]];
      D.runs.forEach((r, i) => {
        const p = shownPath(i, this.gain);
        data.push([p[0], p[1]]);
      });
      const width = Math.max(300, this.host.clientWidth);
      const opts = {
        mode: 2,
        width,
        height: Math.min(460, Math.max(300, Math.round(width * 0.8))),
        scales: {
          x: { time: false, range: (u) => this.ranges(u).x },
          y: { range: (u) => this.ranges(u).y },
        },
        axes: [
          { label: 'x [m]', labelSize: 18, size: 36, values: linearTicks },
          { label: 'y [m]', labelSize: 18, size: axisSize, values: linearTicks },
        ],
        series: [
          {},
          {
            label: 'desired',
            stroke: '#6b7280',
            width: 2,
            dash: [6, 4],
            paths: xyPaths,
            points: { show: false },
            facets: [{ scale: 'x', auto: true }, { scale: 'y', auto: true }],
          },
          ...D.runs.map((r, i) => ({
            label: r.label,
            stroke: runColor(i),
            width: 1.5,
            paths: xyPaths,
            points: { show: false },
            facets: [{ scale: 'x', auto: true }, { scale: 'y', auto: true }],
          })),
        ],
        legend: { show: false },
        cursor: { drag: { x: true, y: true, uni: 40 }, points: { show: false } },
      };
      this.u = new uPlot(opts, data, this.host);
      R.plots.top_view = this.u;
      if (!this.observer) {
        this.observer = new ResizeObserver(() => {
          const w = Math.max(300, this.host.clientWidth);
          if (this.u && Math.abs(w - this.u.width) > 1) this.build();
        });
        this.observer.observe(this.host);
      }
      return this;
    }

    setGain(g) {
      this.gain = g;
      this.build();
    }
  }

  // ---- three.js helpers -----------------------------------------------------------------------

  const V3 = (a) => new THREE.Vector3(a[0], a[1], a[2]);
  // (The design report inlines no three.js: nothing of it is made before a 3D view is.)
  const Y_AXIS = typeof THREE === 'undefined' ? null : new THREE.Vector3(0, 1, 0);

  // A text label facing the camera, `height` tall in world units; `role` ('axis', 'tick' or
  // 'other') is kept for Stage.labelRects.
  function textSprite(text, color, height, onTop = true, role = 'other') {
    const px = 48;
    const c = document.createElement('canvas');
    const ctx = c.getContext('2d');
    ctx.font = `${px}px system-ui, sans-serif`;
    const w = Math.ceil(ctx.measureText(text).width) + 16;
    c.width = w;
    c.height = px + 16;
    ctx.font = `${px}px system-ui, sans-serif`;
    ctx.fillStyle = color;
    ctx.textBaseline = 'middle';
    ctx.fillText(text, 8, c.height / 2);
    const tex = new THREE.CanvasTexture(c);
    tex.minFilter = THREE.LinearFilter;
    const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: tex, depthTest: !onTop, transparent: true }));
    s.scale.set((height * c.width) / c.height, height, 1);
    s.renderOrder = 10;
    s.userData.label = { text, role };
    return s;
  }

  function lineFrom(points, material) {
    const g = new THREE.BufferGeometry();
    const arr = new Float32Array(points.length * 3);
    points.forEach((p, i) => arr.set(p, 3 * i));
    g.setAttribute('position', new THREE.BufferAttribute(arr, 3));
    const line = new THREE.Line(g, material);
    if (material.isLineDashedMaterial) line.computeLineDistances();
    return line;
  }

  function columnsToPoints(xs, ys, zs) {
    return xs.map((x, k) => [x, ys[k], zs[k]]);
  }

  function gravityUp() {
    const g = V3(D.model.gravity);
    return g.lengthSq() > 0 ? g.normalize().negate() : new THREE.Vector3(0, 0, 1);
  }

  // Renderer, camera and orbit controls in `host`, rendering on demand.
  class Stage {
    constructor(host, target, distance, direction) {
      this.host = host;
      this.renderer = new THREE.WebGLRenderer({ antialias: true });
      this.renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
      this.renderer.setClearColor(0xf8fafc, 1);
      host.append(this.renderer.domElement);
      this.scene = new THREE.Scene();
      this.camera = new THREE.PerspectiveCamera(38, 1, distance / 100, distance * 20);
      this.camera.up.copy(gravityUp());
      this.camera.position.copy(target).add(direction.clone().normalize().multiplyScalar(distance));
      this.controls = new THREE.OrbitControls(this.camera, this.renderer.domElement);
      this.controls.target.copy(target);
      this.controls.enableDamping = false;
      this.controls.update();
      this.controls.addEventListener('change', () => this.invalidate());
      this.scene.add(new THREE.AmbientLight(0xffffff, 0.65));
      const sun = new THREE.DirectionalLight(0xffffff, 0.7);
      sun.position.copy(target).add(this.camera.up.clone().multiplyScalar(distance)).add(new THREE.Vector3(distance, distance, 0));
      this.scene.add(sun);
      this.dirty = true;
      this.resize();
      new ResizeObserver(() => this.resize()).observe(host);
    }

    resize() {
      const w = Math.max(200, this.host.clientWidth);
      const h = Math.max(200, this.host.clientHeight);
      if (w === this.width && h === this.height) return;
      this.width = w;
      this.height = h;
      this.renderer.setSize(w, h);
      this.camera.aspect = w / h;
      this.camera.updateProjectionMatrix();
      this.invalidate();
    }

    invalidate() {
      this.dirty = true;
    }

    // Moves the camera along its line of sight, nearer or farther, until every point is in view
    // with `margin` (a fraction of the view's half-width and half-height) to spare.
    fitDistance(points, margin) {
      const cam = this.camera;
      const target = this.controls.target;
      cam.updateMatrixWorld();
      const right = new THREE.Vector3().setFromMatrixColumn(cam.matrixWorld, 0);
      const up = new THREE.Vector3().setFromMatrixColumn(cam.matrixWorld, 1);
      const back = new THREE.Vector3().setFromMatrixColumn(cam.matrixWorld, 2);
      const ty = Math.tan(THREE.MathUtils.degToRad(cam.fov) / 2) * (1 - margin);
      const tx = ty * cam.aspect;
      let d = 0;
      for (const p of points) {
        const c = p.clone().sub(target);
        d = Math.max(d, c.dot(back) + Math.max(Math.abs(c.dot(right)) / tx, Math.abs(c.dot(up)) / ty));
      }
      cam.position.copy(target).addScaledVector(back, d);
      cam.near = d / 100;
      cam.far = d * 20;
      cam.updateProjectionMatrix();
      this.controls.update();
      this.invalidate();
    }

    renderIfNeeded() {
      if (!this.dirty) return;
      this.dirty = false;
      this.renderer.render(this.scene, this.camera);
    }

    // Where the text labels are drawn: {text, role, rect: [left, top, right, bottom]} in CSS
    // pixels of the canvas. A sprite is a quad in the camera's image plane, scale.x by scale.y
    // around its position, so its corners lie along the camera's right and up axes.
    labelRects() {
      this.camera.updateMatrixWorld();
      const right = new THREE.Vector3().setFromMatrixColumn(this.camera.matrixWorld, 0);
      const up = new THREE.Vector3().setFromMatrixColumn(this.camera.matrixWorld, 1);
      return this.labelSprites().map((o) => {
        const c = o.getWorldPosition(new THREE.Vector3());
        const xs = [];
        const ys = [];
        for (const [sx, sy] of [[-1, -1], [1, -1], [1, 1], [-1, 1]]) {
          const p = c.clone().addScaledVector(right, (sx * o.scale.x) / 2).addScaledVector(up, (sy * o.scale.y) / 2).project(this.camera);
          xs.push(((p.x + 1) / 2) * this.width);
          ys.push(((1 - p.y) / 2) * this.height);
        }
        return { ...o.userData.label, rect: [Math.min(...xs), Math.min(...ys), Math.max(...xs), Math.max(...ys)] };
      });
    }

    labelSprites() {
      const out = [];
      this.scene.traverse((o) => o.isSprite && o.userData.label && out.push(o));
      return out;
    }

    // Shows or hides label i of labelRects().
    setLabelVisible(i, on) {
      this.labelSprites()[i].visible = on;
      this.invalidate();
    }

    glInfo() {
      const gl = this.renderer.getContext();
      const ext = gl.getExtension('WEBGL_debug_renderer_info');
      return {
        version: gl.getParameter(gl.VERSION),
        renderer: ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER),
      };
    }
  }

  // Axis arrows at `origin` and a grid of `size` in the plane z = `z`, with tick labels [m] along
  // its x and y edges. z is named at its arrow's tip; x and y at the far ends of their rows of
  // tick labels, in their arrows' colours (at the tips of the arrows, one grid step from the
  // origin, the names would sit on the tick labels).
  function addFrame(scene, origin, length, grid) {
    const o = V3(origin);
    AXES.forEach((a, i) => {
      const dir = new THREE.Vector3();
      dir.setComponent(i, 1);
      scene.add(new THREE.ArrowHelper(dir, o, length, AXIS_COLORS[i], length * 0.12, length * 0.06));
    });
    const zLabel = textSprite('z [m]', AXIS_COLORS[2], length * 0.25, true, 'axis');
    zLabel.position.copy(o).add(new THREE.Vector3(0, 0, length * 1.18));
    scene.add(zLabel);
    const { size, step, z } = grid;
    const n = Math.round(size / step);
    const g = new THREE.GridHelper(size, n, 0xb0b7c3, 0xdde1e7);
    g.rotation.x = Math.PI / 2;
    g.position.set(size / 2, size / 2, z);
    scene.add(g);
    const row = -step * 0.45; // the rows of tick labels, just outside the grid
    let last = 0;
    for (let k = 0; k <= n; k += 2) {
      const v = k * step;
      last = v;
      const lx = textSprite(fmt(v, 3), '#6b7280', step * 0.4, false, 'tick');
      lx.position.set(v, row, z);
      scene.add(lx);
      if (k > 0) {
        const ly = textSprite(fmt(v, 3), '#6b7280', step * 0.4, false, 'tick');
        ly.position.set(row, v, z);
        scene.add(ly);
      }
    }
    const xLabel = textSprite('x [m]', AXIS_COLORS[0], step * 0.45, true, 'axis');
    xLabel.position.set(last + 1.1 * step, row, z);
    scene.add(xLabel);
    const yLabel = textSprite('y [m]', AXIS_COLORS[1], step * 0.45, true, 'axis');
    yLabel.position.set(row, last + 1.1 * step, z);
    scene.add(yLabel);
  }

  // Index of the last sample at or before time t.
  function sampleAt(ts, t) {
    let lo = 0;
    let hi = ts.length - 1;
    if (t >= ts[hi]) return hi;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (ts[mid] <= t) lo = mid;
      else hi = mid - 1;
    }
    return lo;
  }

  // Joint positions A_i, M_i, B_i of sample k of a trace, from q and the passive angles:
  // A_i = slider_origin + slider_axis (slider_axis . q), M_i = A_i + L1 (cos th_i1 u + sin th_i1 v),
  // B_i = M_i + L2 (cos th_i2 u + sin th_i2 v), with (u, v) the axes of limb i's plane.
  function jointsAt(tr, k) {
    const m = D.model;
    const q = new THREE.Vector3(tr.x[k], tr.y[k], tr.z[k]);
    return m.limbs.map((limb, i) => {
      const axis = V3(limb.slider_axis);
      const u = V3(limb.u_axis);
      const v = V3(limb.v_axis);
      const th1 = tr[`th${i + 1}1`][k];
      const th2 = tr[`th${i + 1}2`][k];
      const A = V3(limb.slider_origin).add(axis.clone().multiplyScalar(axis.dot(q)));
      const M = A.clone()
        .add(u.clone().multiplyScalar(m.L1 * Math.cos(th1)))
        .add(v.clone().multiplyScalar(m.L1 * Math.sin(th1)));
      const B = M.clone()
        .add(u.clone().multiplyScalar(m.L2 * Math.cos(th2)))
        .add(v.clone().multiplyScalar(m.L2 * Math.sin(th2)));
      return { A, M, B };
    });
  }

  // ---- 3D view of the CPM ---------------------------------------------------------------------

  class CPMView {
    constructor(parent) {
      const m = D.model;
      this.state = { run: 0, sample: 0, time: 0, playing: false, speed: 1 };
      const controls = el('div', { class: 'controls' });
      this.runSelect = el('select', { 'data-control': 'run', 'aria-label': 'run' });
      D.runs.forEach((r, i) => this.runSelect.append(el('option', { value: i, text: runTitle(r) })));
      this.runSelect.addEventListener('change', () => this.selectRun(Number(this.runSelect.value)));
      this.playButton = el('button', { type: 'button', 'data-control': 'play', text: 'Play' });
      this.playButton.addEventListener('click', () => (this.state.playing ? this.pause() : this.play()));
      this.slider = el('input', { type: 'range', min: 0, max: 0, step: 1, value: 0, 'data-control': 'scrub', 'aria-label': 'time' });
      this.slider.addEventListener('input', () => {
        this.pause();
        this.setSample(Number(this.slider.value));
      });
      this.speedSelect = el('select', { 'data-control': 'speed', 'aria-label': 'speed' });
      for (const s of [0.05, 0.1, 0.25, 0.5, 1, 2]) {
        const o = el('option', { value: s, text: `${s}× real time` });
        if (s === 1) o.selected = true;
        this.speedSelect.append(o);
      }
      this.speedSelect.addEventListener('change', () => (this.state.speed = Number(this.speedSelect.value)));
      this.timeLabel = el('span', { class: 'time' });
      controls.append(
        el('label', {}, 'Run ', this.runSelect),
        this.playButton,
        this.slider,
        this.timeLabel,
        el('label', {}, 'Speed ', this.speedSelect),
      );
      this.host = el('div', { class: 'view3d', 'data-view': 'cpm' });
      this.overlay = el('div', { class: 'overlay' });
      parent.append(controls, this.host);
      const legend = el('div', { class: 'legend' });
      const sw = (c) => el('span', { class: 'swatch', style: `background:${c}` });
      const hex = (c) => '#' + c.toString(16).padStart(6, '0');
      legend.append(
        el('span', {}, sw('#9ca3af'), 'guide rods'),
        el('span', {}, sw('#374151'), 'sliders A_i'),
        ...LIMB_COLORS.map((c, i) => el('span', {}, sw(hex(c)), `limb ${i + 1}: link 1 A${i + 1}–M${i + 1}, link 2 M${i + 1}–B${i + 1}`)),
        el('span', {}, sw('#94a3b8'), 'platform (side 2L)'),
        el('span', {}, sw('#6b7280'), 'desired path (dashed)'),
        el('span', {}, sw('#111827'), 'actual path so far'),
        el('span', {}, sw('#f59e0b'), 'gravity g'),
      );
      parent.append(legend);

      // Guide rods along each slider axis, from the base to beyond the farthest slider position
      // of the desired and the actual paths.
      const pts = columnsToPoints(D.desired.x_d, D.desired.y_d, D.desired.z_d);
      const paths = [pts, ...D.runs.map((r) => columnsToPoints(r.trace.x, r.trace.y, r.trace.z))];
      const box = new THREE.Box3();
      const rods = m.limbs.map((limb) => {
        const axis = V3(limb.slider_axis);
        let far = 0;
        for (const p of paths) for (const q of p) far = Math.max(far, axis.dot(V3(q)));
        const a = V3(limb.slider_origin);
        const b = a.clone().add(axis.multiplyScalar(far + 0.25));
        box.expandByPoint(a);
        box.expandByPoint(b);
        return [a, b];
      });
      pts.forEach((p) => box.expandByPoint(V3(p)));
      const tr0 = D.runs[0].trace;
      jointsAt(tr0, 0).forEach((j) => [j.A, j.M, j.B].forEach((p) => box.expandByPoint(p)));
      const size = box.getSize(new THREE.Vector3()).length();
      const up = gravityUp();
      // Aim a little above the centre: the rods at the top leave more room below.
      const target = box.getCenter(new THREE.Vector3()).add(up.clone().multiplyScalar(0.08 * size));
      const dir = new THREE.Vector3(1.1, 1.5, 0).add(up.clone().multiplyScalar(1.0));
      this.stage = new Stage(this.host, target, size * 1.12, dir);
      this.host.append(this.overlay);
      const scene = this.stage.scene;
      const rodMat = new THREE.MeshStandardMaterial({ color: 0x9ca3af, metalness: 0.3, roughness: 0.5 });
      for (const [a, b] of rods) {
        const rod = new THREE.Mesh(new THREE.CylinderGeometry(0.008, 0.008, 1, 16), rodMat);
        placeCylinder(rod, a, b);
        scene.add(rod);
      }
      const gridSize = Math.ceil(Math.max(box.max.x, box.max.y) * 10) / 10;
      addFrame(scene, [0, 0, 0], 0.2, { size: gridSize, step: 0.1, z: 0 });
      const g = V3(D.model.gravity);
      if (g.lengthSq() > 0) {
        const gDir = g.clone().normalize();
        const gFrom = new THREE.Vector3(0, m.D, 0).add(gDir.clone().multiplyScalar(-0.05)).add(new THREE.Vector3(0.25, 0, 0));
        scene.add(new THREE.ArrowHelper(gDir, gFrom, 0.15, 0xf59e0b, 0.04, 0.025));
        const gl = textSprite('g', '#b45309', 0.05);
        gl.position.copy(gFrom).add(gDir.clone().multiplyScalar(0.19));
        scene.add(gl);
      }

      // Moving parts.
      this.sliders = [];
      this.links1 = [];
      this.links2 = [];
      this.joints = [];
      const sliderMat = new THREE.MeshStandardMaterial({ color: 0x374151, roughness: 0.6 });
      m.limbs.forEach((limb, i) => {
        const s = new THREE.Mesh(new THREE.BoxGeometry(0.07, 0.07, 0.07), sliderMat);
        scene.add(s);
        this.sliders.push(s);
        const mat = new THREE.MeshStandardMaterial({ color: LIMB_COLORS[i], roughness: 0.45 });
        const l1 = new THREE.Mesh(new THREE.CylinderGeometry(0.012, 0.012, 1, 16), mat);
        const l2 = new THREE.Mesh(new THREE.CylinderGeometry(0.009, 0.009, 1, 16), mat);
        scene.add(l1, l2);
        this.links1.push(l1);
        this.links2.push(l2);
        const jm = new THREE.MeshStandardMaterial({ color: 0x111827 });
        const js = ['A', 'M', 'B'].map(() => {
          const j = new THREE.Mesh(new THREE.SphereGeometry(0.016, 16, 12), jm);
          scene.add(j);
          return j;
        });
        this.joints.push(js);
      });
      const side = 2 * m.L;
      this.platform = new THREE.Mesh(
        new THREE.BoxGeometry(side, side, side),
        new THREE.MeshStandardMaterial({ color: 0x94a3b8, transparent: true, opacity: 0.55, roughness: 0.7 }),
      );
      this.platform.add(
        new THREE.LineSegments(new THREE.EdgesGeometry(this.platform.geometry), new THREE.LineBasicMaterial({ color: 0x334155 })),
      );
      scene.add(this.platform);
      const tool = new THREE.Mesh(new THREE.SphereGeometry(0.012, 16, 12), new THREE.MeshStandardMaterial({ color: 0xdc2626 }));
      this.platform.add(tool);

      scene.add(lineFrom(pts, new THREE.LineDashedMaterial({ color: 0x6b7280, dashSize: 0.015, gapSize: 0.01 })));
      this.desiredMarker = new THREE.Mesh(new THREE.SphereGeometry(0.009, 12, 10), new THREE.MeshBasicMaterial({ color: 0x6b7280 }));
      scene.add(this.desiredMarker);
      this.actualPath = null;

      this.selectRun(0);
      this.lastFrame = null;
      const tick = (now) => {
        if (this.state.playing) {
          if (this.lastFrame != null) this.advance(((now - this.lastFrame) / 1000) * this.state.speed);
          this.lastFrame = now;
        }
        this.stage.renderIfNeeded();
        requestAnimationFrame(tick);
      };
      requestAnimationFrame(tick);
    }

    trace() {
      return D.runs[this.state.run].trace;
    }

    selectRun(i) {
      this.state.run = i;
      this.runSelect.value = String(i);
      const tr = this.trace();
      if (this.actualPath) {
        this.stage.scene.remove(this.actualPath);
        this.actualPath.geometry.dispose();
      }
      this.actualPath = lineFrom(columnsToPoints(tr.x, tr.y, tr.z), new THREE.LineBasicMaterial({ color: 0x111827 }));
      this.stage.scene.add(this.actualPath);
      this.slider.max = String(tr.t.length - 1);
      this.setSample(Math.min(this.state.sample, tr.t.length - 1));
    }

    advance(seconds) {
      const ts = this.trace().t;
      let t = this.state.time + seconds;
      if (t >= ts[ts.length - 1]) {
        t = ts[ts.length - 1];
        this.pause();
      }
      this.state.time = t;
      this.showSample(sampleAt(ts, t));
    }

    setSample(k) {
      const ts = this.trace().t;
      k = Math.max(0, Math.min(ts.length - 1, Math.round(k)));
      this.state.time = ts[k];
      this.showSample(k);
    }

    // Poses every moving part at sample k of the selected run from q and the passive angles.
    showSample(k) {
      const tr = this.trace();
      this.state.sample = k;
      const q = new THREE.Vector3(tr.x[k], tr.y[k], tr.z[k]);
      this.platform.position.copy(q);
      jointsAt(tr, k).forEach(({ A, M, B }, i) => {
        this.sliders[i].position.copy(A);
        placeCylinder(this.links1[i], A, M);
        placeCylinder(this.links2[i], M, B);
        [A, M, B].forEach((p, j) => this.joints[i][j].position.copy(p));
      });
      this.desiredMarker.position.set(tr.x[k] + tr.e_x[k], tr.y[k] + tr.e_y[k], tr.z[k] + tr.e_z[k]);
      this.actualPath.geometry.setDrawRange(0, k + 1);
      this.slider.value = String(k);
      const tEnd = tr.t[tr.t.length - 1];
      this.timeLabel.textContent = `t = ${tr.t[k].toFixed(3)} s of ${tEnd.toFixed(3)} s`;
      const e = Math.hypot(tr.e_x[k], tr.e_y[k], tr.e_z[k]);
      const F = [tr.F_x[k], tr.F_y[k], tr.F_z[k]].map((f) => fmt(f, 4)).join(', ');
      this.overlay.textContent = `${D.runs[this.state.run].label}   t = ${tr.t[k].toFixed(3)} s   |e| = ${fmt(e, 3)} m   F = (${F}) N`;
      this.stage.invalidate();
    }

    play() {
      const ts = this.trace().t;
      if (this.state.sample >= ts.length - 1) this.setSample(0);
      this.state.playing = true;
      this.lastFrame = null;
      this.playButton.textContent = 'Pause';
    }

    pause() {
      this.state.playing = false;
      this.playButton.textContent = 'Play';
    }

    // For tests and scripts: where the drawn parts are.
    api() {
      const pos = (o) => o.position.toArray();
      return {
        canvas: this.stage.renderer.domElement,
        state: () => Object.assign({}, this.state),
        selectRun: (i) => this.selectRun(i),
        setSample: (k) => {
          this.pause();
          this.setSample(k);
        },
        play: () => this.play(),
        pause: () => this.pause(),
        platformPosition: () => pos(this.platform),
        joints: () => ({
          A: this.joints.map((j) => pos(j[0])),
          M: this.joints.map((j) => pos(j[1])),
          B: this.joints.map((j) => pos(j[2])),
        }),
        camera: () => this.stage.camera.position.toArray(),
        labels: () => this.stage.labelRects(),
        setLabelVisible: (i, on) => this.stage.setLabelVisible(i, on),
        glInfo: () => this.stage.glInfo(),
      };
    }
  }

  function placeCylinder(mesh, a, b) {
    const d = b.clone().sub(a);
    const len = d.length();
    mesh.position.copy(a).add(b).multiplyScalar(0.5);
    mesh.scale.set(1, Math.max(len, 1e-9), 1);
    if (len > 0) mesh.quaternion.setFromUnitVectors(Y_AXIS, d.multiplyScalar(1 / len));
  }

  // ---- 3D view of the paths -------------------------------------------------------------------

  class PathView {
    constructor(parent) {
      this.gain = 1;
      this.host = el('div', { class: 'view3d small', 'data-view': 'path' });
      parent.append(this.host);
      const legend = el('div', { class: 'legend' });
      legend.append(el('span', {}, el('span', { class: 'swatch', style: 'background:#6b7280' }), 'desired (dashed)'));
      D.runs.forEach((r, i) =>
        legend.append(el('span', {}, el('span', { class: 'swatch', style: `background:${runColor(i)}` }), r.label)),
      );
      parent.append(legend);
      const pts = columnsToPoints(D.desired.x_d, D.desired.y_d, D.desired.z_d);
      const box = new THREE.Box3();
      pts.forEach((p) => box.expandByPoint(V3(p)));
      D.runs.forEach((r) => columnsToPoints(r.trace.x, r.trace.y, r.trace.z).forEach((p) => box.expandByPoint(V3(p))));
      const size = Math.max(box.getSize(new THREE.Vector3()).length(), 0.05);
      this.box = box;
      const target = box.getCenter(new THREE.Vector3());
      const up = gravityUp();
      this.stage = new Stage(this.host, target, size * 1.35, new THREE.Vector3(1, -1.4, 0).add(up.clone().multiplyScalar(1.1)));
      const scene = this.stage.scene;
      scene.add(lineFrom(pts, new THREE.LineDashedMaterial({ color: 0x6b7280, dashSize: size / 80, gapSize: size / 120 })));
      const reach = this.addBoxAxes(scene, box, size);
      this.stage.fitDistance(reach, 0.12);
      this.lines = [];
      this.build();
      const tick = () => {
        this.stage.renderIfNeeded();
        requestAnimationFrame(tick);
      };
      requestAnimationFrame(tick);
    }

    // Edges of the bounding box with tick labels along x, y and z [m], each axis named in its
    // colour farther out than the middle of its row of ticks; an axis with a single tick (a flat
    // path) is named at that tick instead ("z = 0.3 m"). Returns the box's corners and the
    // labels' positions, for framing the view.
    addBoxAxes(scene, box, size) {
      const pad = size * 0.04;
      const lo = box.min.clone().subScalar(pad);
      const hi = box.max.clone().addScalar(pad);
      const helper = new THREE.Box3Helper(new THREE.Box3(lo, hi), 0xcbd5e1);
      scene.add(helper);
      const h = size * 0.036;
      const shown = [];
      for (const x of [lo.x, hi.x]) for (const y of [lo.y, hi.y]) for (const z of [lo.z, hi.z]) shown.push(new THREE.Vector3(x, y, z));
      // The edge of the box that carries each axis's labels, and the direction out of the box in
      // which they stand off it: x along y = lo, z = lo; y along x = lo, z = lo; z up the corner
      // x = hi, y = hi, away from the other two rows.
      const edges = [
        { at: lo, out: new THREE.Vector3(0, -1, 0) },
        { at: lo, out: new THREE.Vector3(0, 0, -1) },
        { at: new THREE.Vector3(hi.x, hi.y, lo.z), out: new THREE.Vector3(1, 1, 0).normalize() },
      ];
      const place = (s, i, v, offset) => {
        s.position.copy(edges[i].at).addScaledVector(edges[i].out, offset);
        s.position.setComponent(i, v);
        scene.add(s);
        shown.push(s.position);
      };
      AXES.forEach((a, i) => {
        const span = hi.getComponent(i) - lo.getComponent(i);
        const ticks = niceTicks(lo.getComponent(i), hi.getComponent(i), span > 0.3 * size ? 4 : 2);
        if (ticks.length < 2) {
          const v = ticks.length ? ticks[0] : lo.getComponent(i) + span / 2;
          place(textSprite(`${a} = ${fmt(v, 4)} m`, AXIS_COLORS[i], h * 1.3, true, 'axis'), i, v, h * 1.6);
          return;
        }
        ticks.forEach((v) => place(textSprite(fmt(v, 4), '#6b7280', h, true, 'tick'), i, v, h * 1.2));
        place(textSprite(`${a} [m]`, AXIS_COLORS[i], h * 1.3, true, 'axis'), i, lo.getComponent(i) + span / 2, h * 4.4);
      });
      return shown;
    }

    build() {
      this.lines.forEach((l) => {
        this.stage.scene.remove(l);
        l.geometry.dispose();
      });
      this.lines = D.runs.map((r, i) => {
        const p = shownPath(i, this.gain);
        const line = lineFrom(columnsToPoints(p[0], p[1], p[2]), new THREE.LineBasicMaterial({ color: runColor(i) }));
        this.stage.scene.add(line);
        return line;
      });
      this.stage.invalidate();
    }

    setGain(g) {
      this.gain = g;
      this.build();
    }
  }

  function niceTicks(lo, hi, count) {
    const span = hi - lo;
    if (!(span > 0)) return [lo];
    const raw = span / count;
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((f) => f * p).find((s) => s >= raw) || 10 * p;
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-12; v += step) out.push(Number(v.toPrecision(12)));
    return out;
  }

  // ---- page -----------------------------------------------------------------------------------

  function metricsTable() {
    const hasPaper = D.runs.some((r) => r.paper);
    const settle = D.simulation.settle_time;
    const head = ['run', 'Kp', 'Kd', 'position RSME [m]'];
    if (hasPaper) head.push('paper', 'ratio');
    head.push('velocity RSME [m/s]');
    if (hasPaper) head.push('paper', 'ratio');
    head.push(`max |e|, t ≥ ${settle} s [m]`);
    if (hasPaper) head.push('spec [m]');
    head.push('peak |F|, max over actuators [N]', 'limit [N]', 'saturated samples [%]', 'samples', 'status');
    const table = el('table', { class: 'metrics', 'data-table': 'metrics' });
    table.append(el('thead', {}, el('tr', {}, ...head.map((h) => el('th', { text: h })))));
    const body = el('tbody');
    D.runs.forEach((r, i) => {
      const m = r.metrics;
      const cells = [
        el('td', {}, el('span', { class: 'swatch', style: `background:${runColor(i)}` }), runTitle(r)),
        el('td', { text: fmtVecGain(r.kp) }),
        el('td', { text: fmtVecGain(r.kd) }),
        el('td', { text: fmt(m.position_rsme, 5), 'data-metric': 'position_rsme' }),
      ];
      const p = r.paper;
      if (hasPaper) {
        cells.push(el('td', { text: p ? fmt(p.position_rsme, 5) : '–', 'data-metric': 'paper_position_rsme' }));
        cells.push(el('td', { text: p ? (m.position_rsme / p.position_rsme).toFixed(3) : '–' }));
      }
      cells.push(el('td', { text: fmt(m.velocity_rsme, 5), 'data-metric': 'velocity_rsme' }));
      if (hasPaper) {
        cells.push(el('td', { text: p ? fmt(p.velocity_rsme, 5) : '–', 'data-metric': 'paper_velocity_rsme' }));
        cells.push(el('td', { text: p ? (m.velocity_rsme / p.velocity_rsme).toFixed(3) : '–' }));
      }
      cells.push(el('td', { text: fmt(m.max_position_error_after_settle, 4), 'data-metric': 'max_position_error_after_settle' }));
      if (hasPaper) {
        const spec = p && p.error_spec != null ? p.error_spec : null;
        const td = el('td', { text: spec == null ? '–' : fmt(spec, 2) });
        if (spec != null) {
          const met = m.max_position_error_after_settle < spec;
          td.append(el('span', { class: met ? 'met' : 'unmet', text: met ? ' met' : ' exceeded' }));
        }
        cells.push(td);
      }
      cells.push(el('td', { text: m.peak_force.toFixed(2), 'data-metric': 'peak_force' }));
      cells.push(el('td', { text: r.max_force == null ? '∞' : fmt(r.max_force, 4) }));
      cells.push(el('td', { text: (100 * m.saturated_fraction).toFixed(2), 'data-metric': 'saturated_percent' }));
      cells.push(el('td', { text: String(m.samples), 'data-metric': 'samples' }));
      cells.push(el('td', { class: 'status', text: r.status.code === 'ok' ? 'ok' : r.status.message }));
      body.append(el('tr', { 'data-run': r.label }, ...cells));
    });
    table.append(body);
    return el('div', { class: 'table-wrap' }, table);
  }

  // Each actuator's sizing figures (metrics.actuators, docs/sizing.md), one row per run and
  // actuator.
  const SIZING_COLUMNS = [
    ['peak_force', 'peak |F| [N]'], ['rms_force', 'RMS F [N]'], ['peak_requested_force', 'peak |F_req| [N]'],
    ['rms_requested_force', 'RMS F_req [N]'], ['peak_speed', 'peak |v| [m/s]'], ['peak_power', 'peak |F v| [W]'],
    ['positive_work', 'positive work [J]'], ['net_work', 'net work [J]'],
    ['positive_work_per_period', 'positive work / period [J]'], ['net_work_per_period', 'net work / period [J]'],
  ];
  function sizingTable() {
    const table = el('table', { class: 'metrics', 'data-table': 'sizing' });
    table.append(el('thead', {}, el('tr', {}, ...['run', 'actuator', ...SIZING_COLUMNS.map((c) => c[1])].map((h) => el('th', { text: h })))));
    const body = el('tbody');
    D.runs.forEach((r, i) => {
      AXES.forEach((a) => {
        const s = r.metrics.actuators[a];
        const cells = [
          el('td', {}, el('span', { class: 'swatch', style: `background:${runColor(i)}` }), runTitle(r)),
          el('td', { text: a }),
          ...SIZING_COLUMNS.map(([k]) => el('td', { text: s[k] == null ? '–' : fmt(s[k], 5), 'data-metric': k })),
        ];
        body.append(el('tr', { 'data-run': r.label, 'data-actuator': a }, ...cells));
      });
    });
    table.append(body);
    return el('div', { class: 'table-wrap' }, table);
  }

  // One actuator's force against its speed at every sample, as SVG: the points (v, F), the
  // actuators' limit +-max_force, and the corners a motor must cover: the run's peak force and
  // peak speed (a box) and its peak power |F v| (hyperbola). R.forceSpeed[id] has what is drawn.
  function forceSpeedBox(r, i, a, k) {
    const id = `force_speed/${runId(i)}/${a}`;
    const F = r.trace['F_' + a], v = r.trace['v' + a];
    const s = r.metrics.actuators[a];
    const box = el('div', { class: 'histogram', 'data-plot': id });
    box.append(el('h3', { text: `${a}: force against speed` }));
    box.append(el('p', { class: 'hint', text: `peak |F| ${fmt(s.peak_force)} N, peak |v| ${fmt(s.peak_speed)} m/s, peak |F v| ${fmt(s.peak_power)} W` +
      (r.max_force == null ? '; no force limit' : `; limit ±${fmt(r.max_force)} N`) }));
    const W = 520, H = 300, padL = 52, padR = 12, padT = 12, padB = 40;
    const svg = svgEl('svg', { viewBox: `0 0 ${W} ${H}`, width: '100%', role: 'img' });
    const vMax = Math.max(1e-9, s.peak_speed) * 1.1;
    const fMax = Math.max(1e-9, s.peak_force, r.max_force == null ? 0 : r.max_force) * 1.1;
    const x = (vv) => padL + ((vv + vMax) / (2 * vMax)) * (W - padL - padR);
    const y = (ff) => padT + ((fMax - ff) / (2 * fMax)) * (H - padT - padB);
    svg.append(svgEl('line', { x1: x(0), y1: padT, x2: x(0), y2: H - padB, stroke: '#9ca3af' }));
    svg.append(svgEl('line', { x1: padL, y1: y(0), x2: W - padR, y2: y(0), stroke: '#9ca3af' }));
    let d = '';
    let n = 0;
    for (let j = 0; j < F.length; j++) {
      if (F[j] == null || v[j] == null) continue;
      d += `M${x(v[j]).toFixed(1)} ${y(F[j]).toFixed(1)}h0.01`;
      n++;
    }
    svg.append(svgEl('path', { d, stroke: AXIS_COLORS[k], 'stroke-width': 3, 'stroke-linecap': 'round', fill: 'none', 'data-series': 'samples' }));
    const limit = r.max_force;
    if (limit != null) {
      for (const f of [limit, -limit]) {
        svg.append(svgEl('line', { x1: padL, y1: y(f), x2: W - padR, y2: y(f), stroke: '#dc2626', 'stroke-dasharray': '6 4', 'data-series': 'limit' }));
      }
    }
    svg.append(svgEl('rect', { x: x(-s.peak_speed), y: y(s.peak_force), width: x(s.peak_speed) - x(-s.peak_speed),
      height: y(-s.peak_force) - y(s.peak_force), fill: 'none', stroke: '#111827', 'stroke-dasharray': '2 3', 'data-series': 'envelope' }));
    if (s.peak_power > 0) {
      for (const sx of [1, -1]) {
        for (const sy of [1, -1]) {
          let p = '';
          const v0 = s.peak_power / fMax;
          for (let q = 0; q <= 40; q++) {
            const vv = v0 + ((vMax - v0) * q) / 40;
            p += `${q === 0 ? 'M' : 'L'}${x(sx * vv).toFixed(1)} ${y((sy * s.peak_power) / vv).toFixed(1)}`;
          }
          svg.append(svgEl('path', { d: p, fill: 'none', stroke: '#6b7280', 'stroke-dasharray': '1 3', 'data-series': 'power' }));
        }
      }
    }
    for (const [xx, t, anchor] of [[padL, fmt(-vMax, 3), 'start'], [W - padR, fmt(vMax, 3), 'end']]) {
      const tx = svgEl('text', { x: xx, y: H - padB + 16, 'text-anchor': anchor, 'font-size': 12, fill: 'currentColor' });
      tx.textContent = t;
      svg.append(tx);
    }
    const xl = svgEl('text', { x: (padL + W - padR) / 2, y: H - 6, 'text-anchor': 'middle', 'font-size': 12, fill: 'currentColor' });
    xl.textContent = `v_${a} [m/s]`;
    svg.append(xl);
    for (const [f, t] of [[fMax, fmt(fMax, 3)], [-fMax, fmt(-fMax, 3)]]) {
      const ty = svgEl('text', { x: padL - 4, y: y(f) + (f > 0 ? 12 : -2), 'text-anchor': 'end', 'font-size': 12, fill: 'currentColor' });
      ty.textContent = t;
      svg.append(ty);
    }
    const yl = svgEl('text', { x: 12, y: (padT + H - padB) / 2, 'text-anchor': 'middle', 'font-size': 12, fill: 'currentColor',
      transform: `rotate(-90 12 ${(padT + H - padB) / 2})` });
    yl.textContent = `F_${a} [N]`;
    svg.append(yl);
    box.append(svg);
    R.forceSpeed[id] = { points: n, limit, peak_force: s.peak_force, peak_speed: s.peak_speed, peak_power: s.peak_power,
      fRange: [-fMax, fMax], vRange: [-vMax, vMax] };
    return box;
  }

  function sizingSection() {
    const s = section('sizing', 'Actuator sizing',
      'Per actuator over the trace\'s samples: peak and RMS of the applied and the requested force, peak speed of the slider (the platform\'s v_i), ' +
      'peak mechanical power |F v|, and the positive (of max(F v, 0)) and net work of F v by the trapezoid rule over the run and, on a periodic path, ' +
      'per period (the mean over the whole periods from t = 0). The plots put each actuator\'s force against its speed at every sample: ' +
      'a motor\'s force-speed curve must cover the points (dotted: the run\'s peak force and speed, and its peak power |F v|); dashed red: the actuators\' limit.');
    s.append(sizingTable());
    R.forceSpeed = {};
    D.runs.forEach((r, i) => {
      if (D.runs.length > 1) s.append(el('h3', { text: runTitle(r) }));
      const g = el('div', { class: 'grid' });
      s.append(g);
      AXES.forEach((a, k) => g.append(forceSpeedBox(r, i, a, k)));
    });
  }

  // The forces at the passive joints (run.joint_forces, simulate --joint-forces,
  // docs/joint-forces.md): each joint's peak |F| and its time, and |F| against time, one plot a
  // joint kind (A_i, M_i, B_i) with the three limbs in their colours of the 3D view.
  const JOINT_KINDS = [
    ['A', 'A_i: slider on link 1'], ['M', 'M_i: link 1 on link 2'], ['B', 'B_i: link 2 on the platform'],
  ];
  function jointForcesSection() {
    const shown = D.runs.map((r, i) => [r, i]).filter(([r]) => r.joint_forces);
    if (shown.length === 0) return false;
    const s = section('joint-forces', 'Forces at the passive joints',
      'The force each passive joint transmits, in the base frame, exerted by the inner body on the outer one (A_i: slider i on link 1, ' +
      'M_i: link 1 on link 2, B_i: link 2 on the platform), from the plant\'s lumped-mass model at each sample\'s state and applied force ' +
      'less friction. Peak: the largest |F| over the samples, at its first sample. The moments about the two axes normal to each pin are ' +
      'statically indeterminate in this rigid model and not shown (docs/joint-forces.md). Drag to zoom, double-click to reset.');
    const table = el('table', { class: 'metrics', 'data-table': 'joint-forces' });
    table.append(el('thead', {}, el('tr', {}, ...['run', 'joint', 'peak |F| [N]', 'at t [s]'].map((h) => el('th', { text: h })))));
    const body = el('tbody');
    for (const [r, i] of shown) {
      for (const [kind] of JOINT_KINDS) {
        for (const limb of [1, 2, 3]) {
          const p = r.joint_forces.peaks[kind + limb];
          body.append(el('tr', { 'data-run': r.label, 'data-joint': kind + limb },
            el('td', {}, el('span', { class: 'swatch', style: `background:${runColor(i)}` }), runTitle(r)),
            el('td', { text: kind + limb }),
            el('td', { text: fmt(p.peak, 5), 'data-metric': 'peak' }),
            el('td', { text: fmt(p.time, 4), 'data-metric': 'time' })));
        }
      }
    }
    table.append(body);
    s.append(el('div', { class: 'table-wrap' }, table));
    for (const [r, i] of shown) {
      if (D.runs.length > 1) s.append(el('h3', { text: runTitle(r) }));
      const g = el('div', { class: 'grid' });
      s.append(g);
      for (const [kind, title] of JOINT_KINDS) {
        new PlotBox(g, {
          id: `joint-forces/${runId(i)}/${kind}`,
          title: `|F| at ${title}`,
          yLabel: '|F| [N]',
          t: r.trace.t,
          series: [1, 2, 3].map((limb) => ({
            label: `|F_${kind}${limb}| [N]`, values: r.joint_forces.norm[kind + limb], color: '#' + LIMB_COLORS[limb - 1].toString(16).padStart(6, '0'), width: 2,
          })),
          height: 220,
          syncKey: 'joint-forces-' + i,
        }).build();
      }
    }
    return true;
  }

  // The pick-and-place figures (run.moves), for the runs on a path that stops.
  function movesSection() {
    const shown = D.runs.map((r, i) => [r, i]).filter(([r]) => (r.moves || []).length > 0);
    if (shown.length === 0) return false;
    const band = shown[0][0].settle_band;
    const s = section('moves', 'Moves (pick and place)',
      `Per move: |e| at the scheduled arrival; the settling time, from the arrival until |e| stays within the band (${fmt(band)} m) ` +
      'up to the end of the move\'s rest window (the next departure, through any dwell; the run\'s end for the last move); the largest |e| during the move and at rest. ' +
      'Cycle time: from the first departure until the last move has settled.');
    const head = ['run', 'move', 'departure [s]', 'arrival [s]', '|e| at arrival [m]', 'settling time [s]', 'max |e| moving [m]', 'max |e| at rest [m]'];
    const table = el('table', { class: 'metrics', 'data-table': 'moves' });
    table.append(el('thead', {}, el('tr', {}, ...head.map((h) => el('th', { text: h })))));
    const body = el('tbody');
    for (const [r, i] of shown) {
      for (const m of r.moves) {
        body.append(el('tr', { 'data-run': r.label, 'data-move': String(m.move) },
          el('td', {}, el('span', { class: 'swatch', style: `background:${runColor(i)}` }), runTitle(r)),
          el('td', { text: String(m.move) }),
          el('td', { text: fmt(m.departure, 6), 'data-metric': 'departure' }),
          el('td', { text: fmt(m.arrival, 6), 'data-metric': 'arrival' }),
          el('td', { text: fmt(m.arrival_error, 5), 'data-metric': 'arrival_error' }),
          el('td', { text: m.settling_time == null ? 'not settled' : fmt(m.settling_time, 5), 'data-metric': 'settling_time' }),
          el('td', { text: fmt(m.max_error_moving, 5), 'data-metric': 'max_error_moving' }),
          el('td', { text: fmt(m.max_error_at_rest, 5), 'data-metric': 'max_error_at_rest' })));
      }
    }
    table.append(body);
    s.append(el('div', { class: 'table-wrap' }, table));
    for (const [r] of shown) {
      s.append(el('p', { class: 'hint', 'data-cycle-time': r.label,
        text: `${runTitle(r)}: cycle time ${r.cycle_time == null ? 'not reached (the last move did not settle)' : fmt(r.cycle_time, 5) + ' s'}.` }));
    }
    return true;
  }

  function section(id, title, ...intro) {
    const s = el('section', { class: 'card', id });
    s.append(el('h2', { text: title }));
    for (const p of intro) s.append(el('p', { class: 'hint' }, p));
    document.getElementById('app').append(s);
    return s;
  }

  // A study's histograms (D.study: a Monte Carlo summary and the values of its runs), as SVG.
  function studySection() {
    const st = D.study;
    const s = section('study', `Monte Carlo: ${st.summary.runs} runs`,
      `Histograms of the metrics over the ${st.summary.ok} runs that ended ok (20 bins each). ` +
      `Stopped on a safety status: ${fmt(100 * st.summary.stopped, 3)}%; invalid draws: ${fmt(100 * st.summary.invalid, 3)}%; ` +
      (st.summary.spec == null ? 'no error spec.' : `meeting the spec max |e| < ${fmt(st.summary.spec)} m: ${fmt(100 * st.summary.meeting_spec, 3)}%.`) +
      ' The runs shown below are the worst three (stops first, then the largest max |e| after settle).');
    const g = el('div', { class: 'grid two' });
    s.append(g);
    for (const [name, values] of Object.entries(st.values)) {
      const box = el('div', { class: 'histogram', 'data-metric': name });
      const m = st.summary.metrics[name];
      box.append(el('h3', { text: name }));
      box.append(el('p', { class: 'hint', text: `mean ${fmt(m.mean)}, sd ${fmt(m.sd)}, p5 ${fmt(m.p5)}, p50 ${fmt(m.p50)}, p95 ${fmt(m.p95)}` }));
      const W = 520, H = 200, pad = 36, bins = 20;
      const svg = svgEl('svg', { viewBox: `0 0 ${W} ${H}`, width: '100%', role: 'img' });
      if (values.length > 0) {
        const lo = Math.min(...values), hi = Math.max(...values);
        const span = hi > lo ? hi - lo : 1;
        const counts = new Array(bins).fill(0);
        for (const v of values) counts[Math.min(bins - 1, Math.floor(((v - lo) / span) * bins))]++;
        const top = Math.max(...counts);
        const bw = (W - 2 * pad) / bins;
        counts.forEach((c, i) => {
          const h = ((H - 2 * pad) * c) / top;
          svg.append(svgEl('rect', { x: pad + i * bw + 1, y: H - pad - h, width: bw - 2, height: h, fill: runColor(0) }));
        });
        svg.append(svgEl('line', { x1: pad, y1: H - pad, x2: W - pad, y2: H - pad, stroke: 'currentColor' }));
        for (const [x, t] of [[pad, fmt(lo)], [W - pad, fmt(hi)]]) {
          const tx = svgEl('text', { x, y: H - pad + 16, 'text-anchor': 'middle', 'font-size': 12, fill: 'currentColor' });
          tx.textContent = t;
          svg.append(tx);
        }
        const ty = svgEl('text', { x: pad - 4, y: pad, 'text-anchor': 'end', 'font-size': 12, fill: 'currentColor' });
        ty.textContent = String(top);
        svg.append(ty);
      }
      box.append(svg);
      g.append(box);
    }
    if (st.draws) {
      scatterPanel(s, {
        id: 'study-scatter',
        metrics: Object.keys(st.values),
        keys: Object.keys(st.draws),
        series: [{ label: 'runs', color: runColor(0), values: st.values, draws: st.draws, rho: st.summary.rank_correlation }],
      });
    }
  }

  // Each metric against each drawn key: the rank correlation table (Spearman's, from the
  // summary's rank_correlation) and the scatter of the pair chosen in it. `spec`: {id, metrics,
  // keys, series: [{label, color, values: {metric: [...]}, draws: {key: [...]}, rho: {metric:
  // {key: r}}}]}: with one series the table has a row a metric; with several, a row a series for
  // the chosen metric. R.scatter holds what is drawn ({metric, key, series: [{label, points}]}).
  function scatterPanel(s, spec) {
    const keys = spec.keys.filter((k) => spec.series.some((sr) => (sr.draws[k] || []).length > 0));
    if (keys.length === 0) return;
    const box = el('div', { class: 'scatter', 'data-plot': spec.id });
    s.append(box);
    box.append(el('h3', { text: 'Metrics against the drawn keys' }));
    box.append(el('p', { class: 'hint', text: 'Spearman\'s rank correlation of each metric with each drawn key over the runs that ended ok ' +
      '(+1: the metric rises with the key, 0: no monotone link); click a cell to plot the pair.' }));
    const pick = { metric: null, key: null };
    let best = -1;
    for (const m of spec.metrics) {
      for (const k of keys) {
        for (const sr of spec.series) {
          const r = sr.rho && sr.rho[m] ? sr.rho[m][k] : null;
          if (r != null && Math.abs(r) > best) [best, pick.metric, pick.key] = [Math.abs(r), m, k];
        }
      }
    }
    if (pick.metric == null) [pick.metric, pick.key] = [spec.metrics[0], keys[0]];
    const tableWrap = el('div', { class: 'table-wrap' });
    const plotWrap = el('div');
    box.append(tableWrap, plotWrap);
    const cell = (sr, m, k) => {
      const r = sr.rho && sr.rho[m] ? sr.rho[m][k] : null;
      const td = el('td', { text: r == null ? '–' : fmt(r, 3), 'data-metric': m, 'data-key': k, class: 'pick' });
      if (m === pick.metric && k === pick.key) td.classList.add('chosen');
      td.addEventListener('click', () => {
        [pick.metric, pick.key] = [m, k];
        draw();
      });
      return td;
    };
    function table() {
      const t = el('table', { class: 'metrics', 'data-table': spec.id });
      const several = spec.series.length > 1;
      t.append(el('thead', {}, el('tr', {}, el('th', { text: several ? `law (${pick.metric})` : 'metric' }), ...keys.map((k) => el('th', { text: k })))));
      const body = el('tbody');
      if (several) {
        for (const sr of spec.series) {
          body.append(el('tr', { 'data-run': sr.label }, el('td', {}, el('span', { class: 'swatch', style: `background:${sr.color}` }), sr.label),
            ...keys.map((k) => cell(sr, pick.metric, k))));
        }
      } else {
        for (const m of spec.metrics) body.append(el('tr', {}, el('td', { text: m }), ...keys.map((k) => cell(spec.series[0], m, k))));
      }
      t.append(body);
      return t;
    }
    function draw() {
      tableWrap.replaceChildren(table());
      const W = 620, H = 300, padL = 64, padR = 14, padT = 12, padB = 44;
      const svg = svgEl('svg', { viewBox: `0 0 ${W} ${H}`, width: '100%', role: 'img' });
      const drawn = { metric: pick.metric, key: pick.key, series: [] };
      const pts = spec.series.map((sr) => {
        const x = sr.draws[pick.key] || [], y = sr.values[pick.metric] || [];
        const p = [];
        for (let i = 0; i < Math.min(x.length, y.length); i++) if (x[i] != null && y[i] != null) p.push([x[i], y[i]]);
        return p;
      });
      const all = pts.flat();
      if (all.length > 0) {
        const span = (v) => {
          const lo = Math.min(...v), hi = Math.max(...v);
          return hi > lo ? [lo, hi] : [lo - 1, hi + 1];
        };
        const [x0, x1] = span(all.map((p) => p[0]));
        const [y0, y1] = span(all.map((p) => p[1]));
        const X = (v) => padL + ((W - padL - padR) * (v - x0)) / (x1 - x0);
        const Y = (v) => H - padB - ((H - padT - padB) * (v - y0)) / (y1 - y0);
        svg.append(svgEl('line', { x1: padL, y1: H - padB, x2: W - padR, y2: H - padB, stroke: 'currentColor' }));
        svg.append(svgEl('line', { x1: padL, y1: padT, x2: padL, y2: H - padB, stroke: 'currentColor' }));
        const text = (x, y, t, a) => {
          const tx = svgEl('text', { x, y, 'text-anchor': a, 'font-size': 12, fill: 'currentColor' });
          tx.textContent = t;
          svg.append(tx);
        };
        text(padL, H - padB + 16, fmt(x0), 'start');
        text(W - padR, H - padB + 16, fmt(x1), 'end');
        text((padL + W - padR) / 2, H - 8, pick.key, 'middle');
        text(padL - 4, H - padB, fmt(y0), 'end');
        text(padL - 4, padT + 10, fmt(y1), 'end');
        text(padL + 6, padT + 10, pick.metric, 'start');
        pts.forEach((p, k) => {
          const sr = spec.series[k];
          for (const [x, y] of p) {
            svg.append(svgEl('circle', { cx: X(x), cy: Y(y), r: 2.5, fill: sr.color, 'fill-opacity': 0.7, 'data-law': sr.label }));
          }
          drawn.series.push({ label: sr.label, points: p });
        });
      }
      plotWrap.replaceChildren(svg);
      if (spec.series.length > 1) {
        const legend = el('div', { class: 'legend' });
        for (const sr of spec.series) legend.append(el('span', {}, el('span', { class: 'swatch', style: `background:${sr.color}` }), sr.label));
        plotWrap.append(legend);
      }
      R.scatter = drawn;
    }
    draw();
  }

  // The estimates of a law with a state (the adaptive law's theta_hat: run.state_names, trace
  // columns of the same names) against time, one plot a parameter, with the plant's value
  // (run.true_state) as a dashed line when the page has it.
  const ESTIMATE_UNITS = { A: 'kg', B: 'kg m²', C: 'N m', E: 'N', fv: 'N s/m', FC: 'N' };
  function estimatesSection() {
    const shown = D.runs.map((r, i) => [r, i]).filter(([r]) => (r.state_names || []).some((n) => n.endsWith('_hat')));
    if (shown.length === 0) return false;
    const s = section('estimates', 'Parameter estimates',
      'The law\'s estimates θ̂ against time (A = (m1 + 2 m2 + m3 + m4)/2, B, C, E of docs/identification.md, then the sliders\' ' +
      'viscous f_v and Coulomb F_C friction); dashed: the plant\'s value, from its masses and friction (drawn for the analytic plant only). ' +
      'Drag to zoom, double-click to reset.');
    for (const [r, i] of shown) {
      s.append(el('h3', { text: runTitle(r) }));
      const g = el('div', { class: 'grid' });
      s.append(g);
      for (const name of r.state_names) {
        const base = name.replace(/_hat$/, '');
        const unit = ESTIMATE_UNITS[base.split('_')[0]];
        const y = unit ? `${name} [${unit}]` : name;
        const series = [{ label: y, values: r.trace[name], color: runColor(i), width: 2 }];
        const truth = r.true_state ? r.true_state[name] : null;
        if (truth != null) {
          series.push({ label: `plant ${base}`, values: r.trace.t.map(() => truth), color: '#6b7280', dash: [6, 4] });
        }
        new PlotBox(g, {
          id: `estimate/${runId(i)}/${name}`,
          title: truth != null ? `${name}, plant ${fmt(truth, 5)}` : name,
          yLabel: y,
          t: r.trace.t,
          series,
          height: 220,
          syncKey: 'estimates-' + i,
        }).build();
      }
    }
    return true;
  }

  // compare's Monte Carlo runs (D.compare): one histogram a metric, one outline a law, on common
  // bins, so that the laws' spreads over the same drawn robots sit side by side.
  function compareStudySection() {
    const C = D.compare;
    const s = section('compare-study', `Monte Carlo: ${C.runs} drawn robots, every law on each`,
      'Histograms of each metric over the runs that ended ok, 24 bins between the smallest and largest value of any law; ' +
      'one outline a law (colours as in the other plots), the counts on the left axis. The table gives each law\'s mean and 95th percentile.');
    const table = el('table', { class: 'metrics', 'data-table': 'compare-study' });
    const head = ['law', 'runs ok', 'stopped [%]'];
    for (const m of C.metrics) head.push(`${m}: mean`, 'p95');
    table.append(el('thead', {}, el('tr', {}, ...head.map((h) => el('th', { text: h })))));
    const body = el('tbody');
    const colour = (label, k) => {
      const i = D.runs.findIndex((r) => r.label === label);
      return runColor(i >= 0 ? i : k);
    };
    C.laws.forEach((law, k) => {
      const sm = law.summary;
      const cells = [el('td', {}, el('span', { class: 'swatch', style: `background:${colour(law.label, k)}` }), law.label),
        el('td', { text: sm ? String(sm.ok) : '–' }), el('td', { text: sm && sm.stopped != null ? fmt(100 * sm.stopped, 3) : '–' })];
      for (const m of C.metrics) {
        const v = sm && sm.metrics[m];
        cells.push(el('td', { text: v && v.mean != null ? fmt(v.mean) : '–' }), el('td', { text: v && v.p95 != null ? fmt(v.p95) : '–' }));
      }
      body.append(el('tr', { 'data-run': law.label }, ...cells));
    });
    table.append(body);
    s.append(el('div', { class: 'table-wrap' }, table));
    const g = el('div', { class: 'grid two' });
    s.append(g);
    R.histograms = {};
    const bins = 24;
    for (const name of C.metrics) {
      const all = C.laws.flatMap((l) => l.values[name]);
      const box = el('div', { class: 'histogram', 'data-metric': name });
      box.append(el('h3', { text: name }));
      const W = 560, H = 230, padL = 40, padR = 12, padT = 12, padB = 36;
      const svg = svgEl('svg', { viewBox: `0 0 ${W} ${H}`, width: '100%', role: 'img' });
      const hist = { lo: null, hi: null, bins, series: [] };
      if (all.length > 0) {
        const lo = Math.min(...all), hi = Math.max(...all);
        const span = hi > lo ? hi - lo : 1;
        hist.lo = lo;
        hist.hi = hi;
        const counts = C.laws.map((l) => {
          const c = new Array(bins).fill(0);
          for (const v of l.values[name]) c[Math.min(bins - 1, Math.floor(((v - lo) / span) * bins))]++;
          return c;
        });
        const top = Math.max(1, ...counts.flat());
        const bw = (W - padL - padR) / bins;
        const yOf = (c) => H - padB - ((H - padT - padB) * c) / top;
        counts.forEach((c, k) => {
          let d = `M ${padL} ${yOf(0)}`;
          c.forEach((n, b) => {
            d += ` L ${padL + b * bw} ${yOf(n)} L ${padL + (b + 1) * bw} ${yOf(n)}`;
          });
          d += ` L ${W - padR} ${yOf(0)}`;
          svg.append(svgEl('path', { d, fill: 'none', stroke: colour(C.laws[k].label, k), 'stroke-width': 2, 'data-law': C.laws[k].label }));
          hist.series.push({ label: C.laws[k].label, counts: c });
        });
        svg.append(svgEl('line', { x1: padL, y1: H - padB, x2: W - padR, y2: H - padB, stroke: 'currentColor' }));
        for (const [x, t, a] of [[padL, fmt(lo), 'start'], [W - padR, fmt(hi), 'end']]) {
          const tx = svgEl('text', { x, y: H - padB + 16, 'text-anchor': a, 'font-size': 12, fill: 'currentColor' });
          tx.textContent = t;
          svg.append(tx);
        }
        const ty = svgEl('text', { x: padL - 4, y: padT + 10, 'text-anchor': 'end', 'font-size': 12, fill: 'currentColor' });
        ty.textContent = String(top);
        svg.append(ty);
      }
      R.histograms[name] = hist;
      box.append(svg);
      const legend = el('div', { class: 'legend' });
      C.laws.forEach((l, k) =>
        legend.append(el('span', {}, el('span', { class: 'swatch', style: `background:${colour(l.label, k)}` }), l.label)));
      box.append(legend);
      g.append(box);
    }
    const keys = [...new Set(C.laws.flatMap((l) => Object.keys(l.draws || {})))];
    if (keys.length > 0) {
      scatterPanel(s, {
        id: 'compare-scatter',
        metrics: C.metrics,
        keys,
        series: C.laws.map((l, k) => ({ label: l.label, color: colour(l.label, k), values: l.values, draws: l.draws || {},
          rho: l.summary ? l.summary.rank_correlation : null })),
      });
    }
  }

  function describeSetup() {
    const tr = D.trajectory;
    const sim = D.simulation;
    let path = tr.type;
    if (tr.type === 'circle') path = `circle, centre (${tr.center.join(', ')}) m, radius ${tr.radius} m, ω = ${fmt(tr.omega, 6)} rad/s`;
    else if (tr.type === 'line') path = `line from (${tr.start.join(', ')}) to (${tr.end.join(', ')}) m`;
    else if (tr.type === 'waypoints') path = `${tr.points.length} waypoints`;
    else if (tr.type === 'spline') path = `spline through ${tr.points.length} points`;
    else if (tr.type === 'fourier') path = `Fourier series of ${tr.a[0].length} harmonics of ${tr.base_frequency} Hz around (${tr.center.join(', ')}) m, ${tr.periods} period(s)`;
    const rb = D.robot;
    const control = sim.control_rate > 0 ? `controller at ${sim.control_rate} Hz (zero-order hold)` : 'controller at every RK4 stage';
    return (
      `Trajectory: ${path}, ${sim.duration} s. Robot: L = ${rb.L}, L1 = ${rb.L1}, L2 = ${rb.L2}, D = ${rb.D} m; ` +
      `posture (${rb.posture.join(', ')}); gravity (${rb.gravity.join(', ')}) m/s². ` +
      `RK4 with dt = ${sim.dt} s, ${control}; samples at ${sim.sample_rate} Hz.`
    );
  }

  function build() {
    const app = document.getElementById('app');
    app.append(el('h1', { text: D.title }));
    if (D.description) app.append(el('div', { class: 'subtitle', text: D.description }));
    app.append(el('div', { class: 'subtitle', text: describeSetup() }));
    if (D.command) {
      app.append(el('div', { class: 'subtitle', 'data-provenance': '' }, `cpmsim ${D.tool_version}: `, el('code', { text: D.command })));
    }
    const toc = el('nav', { class: 'toc' });
    app.append(toc);
    const link = (id, text) => toc.append(el('a', { href: '#' + id, text }));
    if (D.study) link('study', 'Monte Carlo');
    if (D.compare) link('compare-study', 'Monte Carlo by law');
    link('metrics', 'Metrics');
    link('sizing', 'Sizing');
    if (D.runs.some((r) => r.joint_forces)) link('joint-forces', 'Joint forces');
    if (D.runs.some((r) => (r.moves || []).length > 0)) link('moves', 'Moves');
    if (D.runs.length > 1) link('compare', 'Comparison');
    if (D.runs.some((r) => (r.state_names || []).some((n) => n.endsWith('_hat')))) link('estimates', 'Estimates');
    link('cpm', '3D view');
    link('path', 'Path');
    link('desired-forces', 'Desired forces');
    D.runs.forEach((r, i) => link('run-' + i, r.label));

    for (const r of D.runs) {
      if (!r.complete || r.status.code !== 'ok') {
        app.append(el('div', { class: 'warning', text: `${r.label}: ${r.status.message}; its trace ends there.` }));
      }
    }

    if (D.study) studySection();
    if (D.compare) compareStudySection();
    const mt = section('metrics', 'Metrics (eq. 48-49)');
    mt.append(metricsTable());
    mt.append(
      el(
        'p',
        { class: 'hint' },
        'RSME = sqrt(mean |e|²) over the samples. Kp in N/m and Kd in N s/m for the PD family; 1/s² and 1/s for computed torque (its gains act on accelerations).' +
          ' peak |F|: the largest |F_i| over the samples and the three actuators (each actuator\'s own under Actuator sizing).' +
          (D.runs.some((r) => r.paper) ? ' "paper": the values printed in the paper (Table 3, Section 5.4).' : ''),
      ),
    );
    sizingSection();
    jointForcesSection();
    movesSection();

    if (D.runs.length > 1) {
      const cmp = section('compare', 'Comparison of the runs', 'The error magnitudes |e| and |ė| of every run on one axis (log scale; untick for linear). Drag to zoom, double-click to reset.');
      const g = el('div', { class: 'grid two' });
      cmp.append(g);
      const normSeries = (prefix) =>
        D.runs.map((r, i) => ({
          label: `${r.label} [${prefix === 'e' ? 'm' : 'm/s'}]`,
          values: norm3(r.trace[prefix + '_x'], r.trace[prefix + '_y'], r.trace[prefix + '_z']),
          color: runColor(i),
          isNorm: true,
        }));
      // Runs may stop at different times; plot each against the longest time axis.
      const longest = D.runs.reduce((a, r) => (r.trace.t.length > a.length ? r.trace.t : a), []);
      const pad = (s) => Object.assign(s, { values: longest.map((_, k) => (k < s.values.length ? s.values[k] : null)) });
      new PlotBox(g, {
        id: 'compare_position_error',
        title: 'Position error |e| of every run',
        yLabel: '|e| [m]',
        yLogLabel: '|e| [m]',
        t: longest,
        series: normSeries('e').map(pad),
        log: true,
        logToggle: true,
        syncKey: 'compare',
      }).build();
      new PlotBox(g, {
        id: 'compare_velocity_error',
        title: 'Velocity error |ė| of every run',
        yLabel: '|ė| [m/s]',
        yLogLabel: '|ė| [m/s]',
        t: longest,
        series: normSeries('edot').map(pad),
        log: true,
        logToggle: true,
        syncKey: 'compare',
      }).build();
    }

    if (D.runs.some((r) => (r.state_names || []).some((n) => n.endsWith('_hat')))) {
      estimatesSection();
    }

    const cpm = section(
      'cpm',
      '3D view of the CPM',
      'Animated from the trace: the sliders move on their guide rods, the links follow the passive angles th_i1, th_i2 of the trace. Drag to orbit, right-drag (or shift-drag) to pan, wheel to zoom.',
    );
    try {
      R.view3d = new CPMView(cpm).api();
    } catch (err) {
      cpm.append(el('div', { class: 'warning', text: `The 3D view could not be shown: ${err.message}` }));
      console.error(err);
    }

    const path = section(
      'path',
      'Path of the platform: desired and actual',
      'The deviations are small next to the path; "deviation ×" magnifies them (desired + factor × (actual − desired)) in both views. Top view: drag to zoom, double-click to reset.',
    );
    const gainSel = el('select', { 'data-control': 'path-gain' });
    for (const g of [1, 10, 100, 1000]) gainSel.append(el('option', { value: g, text: `deviation ×${g}` }));
    path.append(el('div', { class: 'controls' }, el('label', {}, 'Show ', gainSel)));
    const pathGrid = el('div', { class: 'grid two' });
    path.append(pathGrid);
    const left = el('div', { class: 'plot-box' }, el('div', { class: 'plot-head' }, el('span', { class: 'plot-title', text: '3D path' })));
    pathGrid.append(left);
    let pathView = null;
    try {
      pathView = new PathView(left);
      R.pathView = {
        canvas: pathView.stage.renderer.domElement,
        setGain: (g) => pathView.setGain(g),
        labels: () => pathView.stage.labelRects(),
        setLabelVisible: (i, on) => pathView.stage.setLabelVisible(i, on),
      };
    } catch (err) {
      left.append(el('div', { class: 'warning', text: `The 3D path could not be shown: ${err.message}` }));
      console.error(err);
    }
    const top = new TopView(pathGrid).build();
    gainSel.addEventListener('change', () => {
      const g = Number(gainSel.value);
      top.setGain(g);
      if (pathView) pathView.setGain(g);
    });

    const maxForce = D.runs[0].max_force;
    const df = section(
      'desired-forces',
      'Desired actuator forces from inverse dynamics',
      'F_d = M(q_d) q_d_ddot + G(q_d, q_d_dot) q_d_dot + K(q_d) along the trajectory (the paper\'s Fig. 10), the forces the motion needs without any error. ' +
        'Each axis on its own scale, fitted to its data' +
        (maxForce == null ? '.' : ` (the actuators' limit, ±${fmt(maxForce)} N, is drawn on the plots of each run).`),
    );
    const dfGrid = el('div', { class: 'grid' });
    df.append(dfGrid);
    AXES.forEach((a, i) => {
      new PlotBox(dfGrid, {
        id: `desired_force/${a}`,
        title: `Desired force F_d,${a}`,
        yLabel: `F_d,${a} [N]`,
        t: D.desired.t,
        series: [{ label: `F_d,${a} [N]`, values: D.desired['F_' + a], color: AXIS_COLORS[i] }],
        syncKey: 'desired',
      }).build();
    });

    D.runs.forEach((r, i) => {
      const tr = r.trace;
      const s = section(
        'run-' + i,
        runTitle(r),
        `Kp = ${fmtVecGain(r.kp)}, Kd = ${fmtVecGain(r.kd)}; e = q_d − q, ė = q̇_d − q̇. Drag on a plot to zoom (x and y), double-click to reset; the cursors of the three plots move together.`,
      );
      const g = el('div', { class: 'grid' });
      s.append(g);
      const id = runId(i);
      new PlotBox(g, {
        id: `position_error/${id}`,
        title: 'Position error',
        yLabel: 'e [m]',
        t: tr.t,
        series: xyzSeries(tr, 'e', 'm', true, '|e|'),
        logToggle: true,
        syncKey: 'run-' + i,
      }).build();
      new PlotBox(g, {
        id: `velocity_error/${id}`,
        title: 'Velocity error',
        yLabel: 'ė [m/s]',
        t: tr.t,
        series: xyzSeries(tr, 'edot', 'm/s', true, '|ė|'),
        logToggle: true,
        syncKey: 'run-' + i,
      }).build();
      new PlotBox(g, {
        id: `force/${id}`,
        title: r.max_force == null ? 'Actuator forces (no limit)' : `Actuator forces, limit ±${fmt(r.max_force)} N`,
        yLabel: 'F [N]',
        t: tr.t,
        band: r.max_force,
        series: AXES.map((a, k) => ({ label: `F_${a} [N]`, values: tr['F_' + a], color: AXIS_COLORS[k] })),
        syncKey: 'run-' + i,
      }).build();
      if (tr.F_fric_x) {
        new PlotBox(g, {
          id: `friction/${id}`,
          title: 'Slider friction (opposing the motion)',
          yLabel: 'F_fric [N]',
          t: tr.t,
          series: AXES.map((a, k) => ({ label: `F_fric,${a} [N]`, values: tr['F_fric_' + a], color: AXIS_COLORS[k] })),
          syncKey: 'run-' + i,
        }).build();
      }
    });

    const libs = D.libraries || {};
    app.append(
      el(
        'footer',
        {},
        `Written by cpmsim. Plots: uPlot ${libs.uplot || ''} (MIT licence); 3D: three.js ${libs.three || ''} (MIT licence); both inlined, the file needs no network.`,
      ),
    );
  }

  // ---- workspace report (schema "cpmsim-workspace-report/1") -------------------------------------
  // The usable workspace of workspace --report: its figures, slices of the grid coloured by a
  // measure and its points in 3D. The points arrive as runs of consecutive cubes along x (grid
  // index of the first, length) and per-point columns in grid order (report.hpp,
  // workspace_report_data); they are rebuilt here with the arithmetic of compute_workspace, so
  // that x, y, z are the very doubles of the CSV.

  // Viridis at nine stops (matplotlib's), interpolated linearly in RGB: ordered in lightness,
  // readable in grey and by the colour-blind.
  const VIRIDIS = ['#440154', '#472d7b', '#3b528b', '#2c728e', '#21918c', '#28ae80', '#5ec962', '#addc30', '#fde725']
    .map((c) => [1, 3, 5].map((i) => parseInt(c.slice(i, i + 2), 16)));
  const NOT_USABLE = '#e5e7eb';
  const NO_VALUE = '#9ca3af';
  const PATH_COLOR = '#111827';
  const OUTSIDE_COLOR = '#dc2626';

  function viridis(t) {
    const s = Math.max(0, Math.min(1, t)) * (VIRIDIS.length - 1);
    const i = Math.min(VIRIDIS.length - 2, Math.floor(s));
    const f = s - i;
    return VIRIDIS[i].map((c, k) => Math.round(c + f * (VIRIDIS[i + 1][k] - c)));
  }

  // The usable points: x, y, z and the CSV's columns, plus each point's grid index (gi, gj, gk).
  function workspacePoints(WD = D) {
    const P = WD.points;
    const W = WD.workspace;
    const h = W.resolution;
    const b = W.box.min;
    const n = P.n;
    const pts = { n, x: new Array(n), y: new Array(n), z: new Array(n), gi: new Int32Array(n), gj: new Int32Array(n), gk: new Int32Array(n) };
    let m = 0;
    const runs = P.runs;
    for (let r = 0; r < runs.n.length; r++) {
      const j = runs.j[r];
      const k = runs.k[r];
      const yv = b[1] + h * j + 0.5 * h;
      const zv = b[2] + h * k + 0.5 * h;
      for (let t = 0; t < runs.n[r]; t++, m++) {
        const i = runs.i[r] + t;
        pts.x[m] = b[0] + h * i + 0.5 * h;
        pts.y[m] = yv;
        pts.z[m] = zv;
        pts.gi[m] = i;
        pts.gj[m] = j;
        pts.gk[m] = k;
      }
    }
    if (m !== n) throw new Error(`workspace points: the runs hold ${m} points, the columns ${n}`);
    // A column stored with axis a fastest (then a + 1, then a + 2) goes back to grid order
    // through the same permutation as workspace_report_data's, made from the grid indices.
    const orders = {};
    const axisOrder = (a) => {
      if (orders[a]) return orders[a];
      const g = [pts.gi, pts.gj, pts.gk];
      const b = (a + 1) % 3;
      const c = (a + 2) % 3;
      const key = new Float64Array(n);
      for (let q = 0; q < n; q++) key[q] = (g[c][q] * W.cells[b] + g[b][q]) * W.cells[a] + g[a][q];
      const order = new Int32Array(n);
      for (let q = 0; q < n; q++) order[q] = q;
      order.sort((p, q) => key[p] - key[q]);
      return (orders[a] = order);
    };
    for (const c of ['min_measure', 'min_limb', 'mass_condition', 'K_x', 'K_y', 'K_z', 'force_capability']) {
      if (P[c].length !== n) throw new Error(`workspace points: column ${c} has ${P[c].length} values for ${n} points`);
      const a = AXES.indexOf((P.order && P.order[c]) || 'x');
      if (a < 0) throw new Error(`workspace points: column ${c} in an unknown order ${P.order[c]}`);
      if (a === 0) {
        pts[c] = P[c];
      } else {
        const order = axisOrder(a);
        const out = new Array(n);
        for (let q = 0; q < n; q++) out[order[q]] = P[c][q];
        pts[c] = out;
      }
    }
    pts.max_abs_K = pts.K_x.map((v, k) => Math.max(Math.abs(v), Math.abs(pts.K_y[k]), Math.abs(pts.K_z[k])));
    return pts;
  }

  // The measures a slice and the 3D view can be coloured by: key of the point column, label,
  // unit, log scale (cond(M) spans decades near the singular surfaces).
  function workspaceMeasures(pts) {
    const all = [
      { key: 'min_measure', label: 'least singularity measure min_i |sin(th_i1 − th_i2)|', unit: '' },
      { key: 'mass_condition', label: 'cond(M), λmax / λmin of the mass matrix', unit: '', log: true },
      { key: 'max_abs_K', label: 'max_i |K_i|, the force holding the platform at rest', unit: 'N' },
      { key: 'force_capability', label: 'force capability, the acceleration the actuators give in every direction', unit: 'm/s²' },
    ];
    const out = [];
    for (const m of all) {
      let lo = Infinity;
      let hi = -Infinity;
      for (const v of pts[m.key]) {
        if (v == null || !Number.isFinite(v) || (m.log && !(v > 0))) continue;
        if (v < lo) lo = v;
        if (v > hi) hi = v;
      }
      if (!(lo <= hi)) continue; // no finite value (no force limit: the capability is infinite)
      const log = m.log && hi / lo > 10;
      out.push(Object.assign({}, m, { lo, hi, log }));
    }
    return out;
  }

  // Position in [0, 1] of v on measure m's colour scale, or null where v has no colour.
  function scaleOf(m, v) {
    if (v == null || !Number.isFinite(v)) return null;
    if (m.log) return v > 0 ? (m.hi > m.lo ? Math.log(v / m.lo) / Math.log(m.hi / m.lo) : 0.5) : null;
    return m.hi > m.lo ? (v - m.lo) / (m.hi - m.lo) : 0.5;
  }

  // The three orientations of a slice: the axes drawn across and up, and the one held.
  const PLANES = [
    { id: 'xy', name: 'x-y plane at a chosen z', u: 0, v: 1, w: 2 },
    { id: 'yz', name: 'y-z plane at a chosen x', u: 1, v: 2, w: 0 },
    { id: 'zx', name: 'z-x plane at a chosen y', u: 2, v: 0, w: 1 },
  ];
  const GRID_INDEX = ['gi', 'gj', 'gk'];

  // A colour bar for measure m: the scale's ends and middle, and the two greys.
  function colourLegend(host, m) {
    host.replaceChildren();
    const W = 320;
    const c = el('canvas', { width: W, height: 14, class: 'colour-bar', 'data-legend': m.key });
    const ctx = c.getContext('2d');
    for (let x = 0; x < W; x++) {
      const [r, g, b] = viridis(x / (W - 1));
      ctx.fillStyle = `rgb(${r},${g},${b})`;
      ctx.fillRect(x, 0, 1, 14);
    }
    const at = (t) => (m.log ? m.lo * Math.pow(m.hi / m.lo, t) : m.lo + t * (m.hi - m.lo));
    const unit = m.unit ? ` ${m.unit}` : '';
    host.append(
      el('span', { class: 'legend-end' }, fmt(at(0), 4)),
      c,
      el('span', { class: 'legend-end' }, fmt(at(1), 4) + unit),
      el('span', { class: 'hint' }, `middle ${fmt(at(0.5), 4)}${m.log ? ' (log scale)' : ''}`),
      el('span', {}, el('span', { class: 'swatch', style: `background:${NOT_USABLE}` }), 'not usable'),
    );
    if (m.key === 'force_capability') host.append(el('span', {}, el('span', { class: 'swatch', style: `background:${NO_VALUE}` }), 'no value'));
  }

  // Slices of the grid: every cube of the bounding box in the plane, the usable ones coloured
  // by the chosen measure, the task path projected onto the plane.
  class SliceView {
    // hooks: onMeasure(m) after the measure changed, onDraw(plane, index) after every drawing.
    // WD: the data of the workspace drawn (keys of workspace_report_data; D on the workspace page,
    // the chosen member's on the design page).
    constructor(parent, pts, measures, hooks, WD = D) {
      this.WD = WD;
      this.pts = pts;
      this.measures = measures;
      this.hooks = hooks || {};
      const W = this.WD.workspace;
      this.cells = W.cells;
      // Per orientation, the points bucketed by their index along the held axis (CSR).
      this.buckets = [0, 1, 2].map((a) => {
        const idx = pts[GRID_INDEX[a]];
        const start = new Int32Array(W.cells[a] + 1);
        for (let m = 0; m < pts.n; m++) start[idx[m] + 1]++;
        for (let k = 0; k < W.cells[a]; k++) start[k + 1] += start[k];
        const fill = start.slice(0, W.cells[a]);
        const order = new Int32Array(pts.n);
        for (let m = 0; m < pts.n; m++) order[fill[idx[m]]++] = m;
        return { start, order };
      });
      this.state = { plane: 'xy', index: 0, measure: measures.length ? measures[0].key : null, path: true };
      const controls = el('div', { class: 'controls' });
      this.planeSelect = el('select', { 'data-control': 'slice-plane', 'aria-label': 'slice orientation' });
      for (const p of PLANES) this.planeSelect.append(el('option', { value: p.id, text: p.name }));
      this.planeSelect.addEventListener('change', () => this.setPlane(this.planeSelect.value));
      this.slider = el('input', { type: 'range', min: 0, max: 0, step: 1, value: 0, 'data-control': 'slice-index', 'aria-label': 'slice position' });
      this.slider.addEventListener('input', () => this.setIndex(Number(this.slider.value)));
      this.measureSelect = el('select', { 'data-control': 'measure', 'aria-label': 'measure' });
      for (const m of measures) this.measureSelect.append(el('option', { value: m.key, text: m.label }));
      this.measureSelect.addEventListener('change', () => this.setMeasure(this.measureSelect.value));
      this.label = el('span', { class: 'time' });
      controls.append(el('label', {}, 'Slice ', this.planeSelect), this.slider, this.label, el('label', {}, 'Colour by ', this.measureSelect));
      this.legend = el('div', { class: 'legend colour-legend' });
      this.host = el('div', { class: 'slice-host', 'data-view': 'slice' });
      this.canvas = el('canvas', { class: 'slice' });
      this.tip = el('div', { class: 'slice-tip hint', text: 'Point at a cube for its values.' });
      this.host.append(this.canvas);
      parent.append(controls, this.legend, this.host, this.tip);
      this.canvas.addEventListener('mousemove', (e) => this.hover(e));
      this.observer = new ResizeObserver(() => {
        if (Math.abs(this.host.clientWidth - (this.drawnWidth || 0)) > 1) this.draw();
      });
      this.observer.observe(this.host);
    }

    plane() {
      return PLANES.find((p) => p.id === this.state.plane);
    }

    measure() {
      return this.measures.find((m) => m.key === this.state.measure) || null;
    }

    // The slice through the task path (its mean along the held axis) or else through the middle
    // of the usable points.
    defaultIndex(p) {
      const W = this.WD.workspace;
      const h = W.resolution;
      const S = this.WD.path && this.WD.path.samples;
      let c;
      if (S && S.x.length) {
        const col = S[AXES[p.w]];
        c = col.reduce((a, b) => a + b, 0) / col.length;
      } else if (W.usable_extent) {
        c = (W.usable_extent.min[p.w] + W.usable_extent.max[p.w]) / 2;
      } else {
        c = (W.box.min[p.w] + W.box.max[p.w]) / 2;
      }
      const k = Math.floor((c - W.box.min[p.w]) / h);
      return Math.max(0, Math.min(W.cells[p.w] - 1, k));
    }

    setPlane(id, index) {
      this.state.plane = id;
      this.planeSelect.value = id;
      const p = this.plane();
      this.slider.max = String(Math.max(0, this.cells[p.w] - 1));
      this.setIndex(index == null ? this.defaultIndex(p) : index);
    }

    setIndex(k) {
      const p = this.plane();
      this.state.index = Math.max(0, Math.min(this.cells[p.w] - 1, Math.round(k)));
      this.slider.value = String(this.state.index);
      this.draw();
    }

    setMeasure(key) {
      this.state.measure = key;
      this.measureSelect.value = key;
      colourLegend(this.legend, this.measure());
      this.draw();
      if (this.hooks.onMeasure) this.hooks.onMeasure(this.measure());
    }

    // Centre of slice k along axis a [m].
    sliceValue(a, k) {
      const W = this.WD.workspace;
      return W.box.min[a] + W.resolution * k + 0.5 * W.resolution;
    }

    draw() {
      const p = this.plane();
      const W = this.WD.workspace;
      const h = W.resolution;
      const nu = this.cells[p.u];
      const nv = this.cells[p.v];
      const width = Math.max(300, this.host.clientWidth);
      this.drawnWidth = this.host.clientWidth;
      const ml = 60, mr = 16, mt = 12, mb = 44;
      const cell = Math.max(1, Math.min((width - ml - mr) / Math.max(1, nu), 560 / Math.max(1, nv)));
      const pw = cell * nu;
      const ph = cell * nv;
      const height = Math.ceil(ph + mt + mb);
      const dpr = Math.min(2, window.devicePixelRatio || 1);
      this.canvas.width = Math.round(width * dpr);
      this.canvas.height = Math.round(height * dpr);
      this.canvas.style.width = `${width}px`;
      this.canvas.style.height = `${height}px`;
      const ctx = this.canvas.getContext('2d');
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      ctx.fillStyle = '#ffffff';
      ctx.fillRect(0, 0, width, height);
      const x0 = ml;
      const y0 = mt + ph; // the plot's bottom: v grows upwards
      ctx.fillStyle = NOT_USABLE;
      ctx.fillRect(x0, mt, pw, ph);
      const m = this.measure();
      const { start, order } = this.buckets[p.w];
      const k = this.state.index;
      const gu = this.pts[GRID_INDEX[p.u]];
      const gv = this.pts[GRID_INDEX[p.v]];
      const values = m ? this.pts[m.key] : null;
      this.lookup = new Int32Array(nu * nv).fill(-1);
      let drawn = 0;
      for (let s = start[k]; s < start[k + 1]; s++) {
        const q = order[s];
        const t = m ? scaleOf(m, values[q]) : null;
        if (t == null) {
          ctx.fillStyle = NO_VALUE;
        } else {
          const [r, g, b] = viridis(t);
          ctx.fillStyle = `rgb(${r},${g},${b})`;
        }
        // Whole pixels where the cubes are a pixel or more, so that neighbours leave no seams.
        const left = Math.round(x0 + gu[q] * cell);
        const right = Math.round(x0 + (gu[q] + 1) * cell);
        const top = Math.round(y0 - (gv[q] + 1) * cell);
        const bottom = Math.round(y0 - gv[q] * cell);
        ctx.fillRect(left, top, Math.max(1, right - left), Math.max(1, bottom - top));
        this.lookup[gu[q] + nu * gv[q]] = q;
        drawn++;
      }
      ctx.strokeStyle = '#6b7280';
      ctx.lineWidth = 1;
      ctx.strokeRect(x0 - 0.5, mt - 0.5, pw + 1, ph + 1);
      // Ticks [m] along both axes.
      const umin = W.box.min[p.u];
      const vmin = W.box.min[p.v];
      const toX = (u) => x0 + ((u - umin) / h) * cell;
      const toY = (v) => y0 - ((v - vmin) / h) * cell;
      ctx.fillStyle = '#374151';
      ctx.font = '12px system-ui, sans-serif';
      ctx.textAlign = 'center';
      ctx.textBaseline = 'top';
      // Ticks summed in floating point land a hair off zero (-5.55e-17): shown as 0.
      const ticks = (lo, hi, count) => niceTicks(lo, hi, count).map((t) => (Math.abs(t) < 1e-9 * (hi - lo) ? 0 : t));
      for (const u of ticks(umin, umin + nu * h, Math.max(2, Math.floor(pw / 90)))) {
        ctx.fillRect(toX(u), y0, 1, 5);
        ctx.fillText(fmt(u, 3), toX(u), y0 + 7);
      }
      ctx.fillText(`${AXES[p.u]} [m]`, x0 + pw / 2, y0 + 24);
      ctx.textAlign = 'right';
      ctx.textBaseline = 'middle';
      for (const v of ticks(vmin, vmin + nv * h, Math.max(2, Math.floor(ph / 60)))) {
        ctx.fillRect(x0 - 5, toY(v), 5, 1);
        ctx.fillText(fmt(v, 3), x0 - 7, toY(v));
      }
      ctx.save();
      ctx.translate(14, mt + ph / 2);
      ctx.rotate(-Math.PI / 2);
      ctx.textAlign = 'center';
      ctx.fillText(`${AXES[p.v]} [m]`, 0, 0);
      ctx.restore();
      // The task path, projected orthogonally onto the plane.
      const S = this.WD.path && this.WD.path.samples;
      let pathPoints = 0;
      if (this.state.path && S && S.x.length > 0) {
        const U = S[AXES[p.u]];
        const V = S[AXES[p.v]];
        ctx.save();
        ctx.beginPath();
        ctx.rect(x0, mt, pw, ph);
        ctx.clip();
        ctx.strokeStyle = PATH_COLOR;
        ctx.lineWidth = 2;
        ctx.setLineDash([6, 4]);
        ctx.beginPath();
        U.forEach((u, i) => (i === 0 ? ctx.moveTo(toX(u), toY(V[i])) : ctx.lineTo(toX(u), toY(V[i]))));
        ctx.stroke();
        pathPoints = U.length;
        if (!this.WD.path.inside && this.WD.path.first_outside_point) {
          const q = this.WD.path.first_outside_point;
          ctx.setLineDash([]);
          ctx.fillStyle = OUTSIDE_COLOR;
          ctx.beginPath();
          ctx.arc(toX(q[p.u]), toY(q[p.v]), 5, 0, 2 * Math.PI);
          ctx.fill();
        }
        ctx.restore();
      }
      const value = this.sliceValue(p.w, k);
      this.label.textContent = `${AXES[p.w]} = ${fmt(value, 4)} m (slice ${k + 1} of ${this.cells[p.w]}): ${drawn} usable of ${nu * nv} cubes`;
      this.drawn = { plane: p.id, axis: AXES[p.w], index: k, value, cells: drawn, planeCells: nu * nv, nu, nv, cellPx: cell,
        plot: [x0, mt, x0 + pw, mt + ph], width, height, measure: m ? m.key : null, pathPoints };
      if (this.hooks.onDraw) this.hooks.onDraw(p, k);
    }

    // The values of the cube under the pointer.
    hover(e) {
      const d = this.drawn;
      if (!d) return;
      const r = this.canvas.getBoundingClientRect();
      const cx = e.clientX - r.left;
      const cy = e.clientY - r.top;
      const u = Math.floor((cx - d.plot[0]) / d.cellPx);
      const v = Math.floor((d.plot[3] - cy) / d.cellPx);
      if (u < 0 || v < 0 || u >= d.nu || v >= d.nv) return;
      const q = this.lookup[u + d.nu * v];
      const P = this.pts;
      if (q < 0) {
        this.tip.textContent = 'Not usable here.';
        return;
      }
      this.tip.textContent = `(${fmt(P.x[q], 4)}, ${fmt(P.y[q], 4)}, ${fmt(P.z[q], 4)}) m: least |sin| ${fmt(P.min_measure[q], 4)} (limb ${P.min_limb[q]}), ` +
        `cond(M) ${fmt(P.mass_condition[q], 4)}, K = (${[P.K_x[q], P.K_y[q], P.K_z[q]].map((v) => fmt(v, 4)).join(', ')}) N, ` +
        `force capability ${P.force_capability[q] == null ? '∞' : fmt(P.force_capability[q], 4) + ' m/s²'}`;
    }
  }

  // The usable points in 3D, coloured as the slice, with the task path, the guide rods, the base
  // frame and the current slice's outline.
  class WorkspaceView {
    constructor(parent, pts, WD = D) {
      this.WD = WD;
      this.pts = pts;
      const W = this.WD.workspace;
      const m = this.WD.model;
      this.host = el('div', { class: 'view3d', 'data-view': 'workspace' });
      parent.append(this.host);
      const legend = el('div', { class: 'legend' });
      const sw = (c) => el('span', { class: 'swatch', style: `background:${c}` });
      legend.append(
        el('span', {}, sw('#9ca3af'), 'guide rods'),
        el('span', {}, sw(PATH_COLOR), 'task path'),
        el('span', {}, sw('#f97316'), 'the slice shown above'),
        el('span', {}, 'points coloured as the slice'),
      );
      parent.append(legend);
      const box = new THREE.Box3();
      const lo = W.usable_extent ? W.usable_extent.min : W.box.min;
      const hi = W.usable_extent ? W.usable_extent.max : W.box.max;
      box.expandByPoint(V3(lo));
      box.expandByPoint(V3(hi));
      const rods = m.limbs.map((limb) => {
        const a = V3(limb.slider_origin);
        const axis = V3(limb.slider_axis);
        const b = a.clone().add(axis.clone().multiplyScalar(axis.dot(V3(hi)) + 0.15));
        return [a, b];
      });
      const frame = box.clone();
      for (const [a, b] of rods) frame.expandByPoint(a).expandByPoint(b);
      frame.expandByPoint(new THREE.Vector3(0, 0, 0));
      const size = frame.getSize(new THREE.Vector3()).length();
      const up = gravityUp();
      const target = box.getCenter(new THREE.Vector3());
      this.stage = new Stage(this.host, target, size * 1.1, new THREE.Vector3(1.3, 1.6, 0).add(up.clone().multiplyScalar(1.0)));
      const scene = this.stage.scene;
      const rodMat = new THREE.MeshStandardMaterial({ color: 0x9ca3af, metalness: 0.3, roughness: 0.5 });
      for (const [a, b] of rods) {
        const rod = new THREE.Mesh(new THREE.CylinderGeometry(0.008, 0.008, 1, 16), rodMat);
        placeCylinder(rod, a, b);
        scene.add(rod);
      }
      const gridSize = Math.max(0.1, Math.ceil(Math.max(frame.max.x, frame.max.y) * 10) / 10);
      addFrame(scene, [0, 0, 0], 0.2, { size: gridSize, step: 0.1, z: 0 });

      const n = pts.n;
      const pos = new Float32Array(3 * n);
      for (let k = 0; k < n; k++) {
        pos[3 * k] = pts.x[k];
        pos[3 * k + 1] = pts.y[k];
        pos[3 * k + 2] = pts.z[k];
      }
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
      g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(3 * n), 3));
      this.points = new THREE.Points(g, new THREE.PointsMaterial({ size: 0.8 * W.resolution, vertexColors: true, sizeAttenuation: true }));
      scene.add(this.points);

      const S = this.WD.path && this.WD.path.samples;
      if (S && S.x.length > 1) {
        this.path = lineFrom(columnsToPoints(S.x, S.y, S.z), new THREE.LineBasicMaterial({ color: PATH_COLOR, depthTest: false }));
        this.path.renderOrder = 5;
        scene.add(this.path);
      }
      if (this.WD.path && !this.WD.path.inside && this.WD.path.first_outside_point) {
        const mark = new THREE.Mesh(new THREE.SphereGeometry(Math.max(0.006, 0.4 * W.resolution), 16, 12), new THREE.MeshBasicMaterial({ color: OUTSIDE_COLOR }));
        mark.position.copy(V3(this.WD.path.first_outside_point));
        scene.add(mark);
      }
      this.outline = new THREE.LineLoop(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0xf97316 }));
      scene.add(this.outline);
      // "Cut at the slice": the points beyond the slice's plane clipped away, the inside shown.
      this.cut = new THREE.Plane(new THREE.Vector3(0, 0, -1), 0);
      this.stage.renderer.localClippingEnabled = true;
      const tick = () => {
        this.stage.renderIfNeeded();
        requestAnimationFrame(tick);
      };
      requestAnimationFrame(tick);
    }

    colour(m) {
      const c = this.points.geometry.getAttribute('color');
      const values = m ? this.pts[m.key] : null;
      const grey = [156 / 255, 163 / 255, 175 / 255];
      for (let k = 0; k < this.pts.n; k++) {
        const t = m ? scaleOf(m, values[k]) : null;
        if (t == null) {
          c.setXYZ(k, grey[0], grey[1], grey[2]);
        } else {
          const [r, g, b] = viridis(t);
          c.setXYZ(k, r / 255, g / 255, b / 255);
        }
      }
      c.needsUpdate = true;
      this.stage.invalidate();
    }

    // Clips the points beyond the slice's plane (on) or shows them all.
    setCut(on) {
      this.points.material.clippingPlanes = on ? [this.cut] : [];
      this.points.material.needsUpdate = true;
      this.stage.invalidate();
    }

    // The outline of the slice of axis `a` at index k: the box's rectangle in that plane; the cut
    // keeps the points up to the slice's far face.
    showSlice(p, k) {
      const W = this.WD.workspace;
      const w = W.box.min[p.w] + W.resolution * k + 0.5 * W.resolution;
      const normal = new THREE.Vector3();
      normal.setComponent(p.w, -1);
      this.cut.set(normal, w + 0.5 * W.resolution);
      const corner = (u, v) => {
        const c = [0, 0, 0];
        c[p.u] = u;
        c[p.v] = v;
        c[p.w] = w;
        return c;
      };
      const [u0, u1] = [W.box.min[p.u], W.box.min[p.u] + W.cells[p.u] * W.resolution];
      const [v0, v1] = [W.box.min[p.v], W.box.min[p.v] + W.cells[p.v] * W.resolution];
      const arr = new Float32Array([...corner(u0, v0), ...corner(u1, v0), ...corner(u1, v1), ...corner(u0, v1)]);
      this.outline.geometry.setAttribute('position', new THREE.BufferAttribute(arr, 3));
      this.outline.geometry.computeBoundingSphere();
      this.stage.invalidate();
    }
  }

  // The headline figures: volume, grid, robot, extremes and the task path.
  function workspaceFigures(WD = D) {
    const W = WD.workspace;
    const P = WD.path;
    const rb = WD.robot;
    const vec = (q) => `(${q.map((v) => fmt(v, 4)).join(', ')}) m`;
    const rows = [
      ['volume', `${fmt(W.volume, 6)} m³ ± ${fmt(W.volume_error_bound, 3)} m³`, 'volume'],
      ['enclosure', `${fmt(W.volume_lower, 6)} m³ ≤ V ≤ ${fmt(W.volume_upper, 6)} m³ (${fmt(100 * W.volume / W.box.volume, 3)}% of the bounding box)`, 'enclosure'],
      ['usable grid points', `${W.usable_points} of ${W.grid_points} (${W.cells.join(' × ')} cubes of ${fmt(W.resolution, 4)} m; boundary cubes bisected ${W.refine} times)`, 'usable_points'],
      ['margin', `every limb's |sin(th_i1 − th_i2)| ≥ ${fmt(W.margin, 4)}`, 'margin'],
      ['robot', `${WD.robot_label ? WD.robot_label + ': ' : ''}L = ${rb.L}, L1 = ${rb.L1}, L2 = ${rb.L2}, D = ${rb.D} m; posture (${rb.posture.join(', ')})` +
        (rb.stroke ? `; strokes ${JSON.stringify(rb.stroke)} m` : '') + (W.max_force == null ? '; no force limit' : `; max_force ${fmt(W.max_force, 4)} N`), 'robot'],
    ];
    if (W.usable_extent) rows.push(['extent', AXES.map((a, i) => `${a} ∈ [${fmt(W.usable_extent.min[i], 4)}, ${fmt(W.usable_extent.max[i], 4)}]`).join(', ') + ' m', 'extent']);
    const ext = [
      ['min_measure', 'least singularity measure', ''],
      ['max_mass_condition', 'largest cond(M)', ''],
      ['max_holding_force', 'largest |K_i|', ' N'],
      ['min_force_capability', 'least force capability', ' m/s²'],
    ];
    for (const [k, name, unit] of ext) {
      const e = W[k];
      if (e && e.value != null) rows.push([name, `${fmt(e.value, 4)}${unit} at ${vec(e.q)}`, k]);
    }
    if (P) {
      rows.push(['task path', P.inside ? 'lies inside the usable workspace' : `LEAVES the usable workspace at t = ${fmt(P.first_outside_time, 5)} s, q_d = ${vec(P.first_outside_point)}`, 'path_inside']);
      if (P.min_singularity_measure != null) {
        rows.push(['least measure on the path', `${fmt(P.min_singularity_measure, 4)} (limb ${P.min_singularity_limb}) at t = ${fmt(P.min_singularity_time, 5)} s, ${vec(P.min_singularity_point)}`, 'path_min_measure']);
      }
    }
    const table = el('table', { class: 'metrics figures', 'data-table': 'workspace-figures' });
    const body = el('tbody');
    for (const [name, text, key] of rows) body.append(el('tr', { 'data-figure': key }, el('th', { text: name }), el('td', { text })));
    table.append(body);
    return el('div', { class: 'table-wrap' }, table);
  }

  function buildWorkspace() {
    const app = document.getElementById('app');
    app.append(el('h1', { text: D.title }));
    if (D.description) app.append(el('div', { class: 'subtitle', text: D.description }));
    if (D.command) {
      app.append(el('div', { class: 'subtitle', 'data-provenance': '' }, `cpmsim ${D.tool_version}: `, el('code', { text: D.command })));
    }
    const toc = el('nav', { class: 'toc' });
    app.append(toc);
    for (const [id, text] of [['figures', 'Figures'], ['slices', 'Slices'], ['workspace-3d', '3D view']]) toc.append(el('a', { href: '#' + id, text }));
    if (D.path && !D.path.inside) {
      app.append(el('div', { class: 'warning', text: `The task path leaves the usable workspace at t = ${fmt(D.path.first_outside_time, 5)} s (red dot on the slices and in 3D).` }));
    }
    const pts = workspacePoints();
    const measures = workspaceMeasures(pts);
    const fig = section('figures', 'The usable workspace',
      'Usable: every limb reaches, every limb\'s singularity measure is at least the margin and every slider is within its stroke. ' +
      'The volume is counted on the grid, each cube classified exactly and the boundary cubes bisected, so that the true volume lies in the enclosure.');
    fig.append(workspaceFigures());
    const sl = section('slices', 'Slices of the grid',
      'One plane of cubes of the grid at a time, the usable ones coloured by the chosen measure (over all the usable points, so that slices compare), the rest grey; ' +
      'the task path (dashed) projected onto the plane. Pick the orientation, move the slider through the grid, point at a cube for its values.');
    const ws = { points: pts, measures: measures.map((m) => ({ key: m.key, lo: m.lo, hi: m.hi, log: m.log })) };
    R.workspace = ws;
    let view = null;
    const slices = new SliceView(sl, pts, measures, {
      onMeasure: (m) => view && view.colour(m),
      onDraw: (p, k) => view && view.showSlice(p, k),
    });
    const v3 = section('workspace-3d', '3D view of the usable workspace',
      'Every usable grid point, coloured as the slices; the task path as a line, the current slice outlined, the guide rods and the base frame. Drag to orbit, right-drag (or shift-drag) to pan, wheel to zoom.');
    const cutBox = el('input', { type: 'checkbox', 'data-control': 'cut' });
    v3.append(el('div', { class: 'controls' }, el('label', { class: 'toggle' }, cutBox, ' cut at the slice (hide the points beyond its plane)')));
    cutBox.addEventListener('change', () => view && view.setCut(cutBox.checked));
    try {
      view = new WorkspaceView(v3, pts);
      view.colour(measures[0] || null);
      ws.view3d = {
        canvas: view.stage.renderer.domElement,
        points: () => view.points.geometry.getAttribute('position').count,
        drawnPoints: () => Math.min(view.points.geometry.drawRange.count, view.points.geometry.getAttribute('position').count),
        positions: () => Array.from(view.points.geometry.getAttribute('position').array),
        setCut: (on) => {
          cutBox.checked = on;
          view.setCut(on);
        },
        labels: () => view.stage.labelRects(),
        glInfo: () => view.stage.glInfo(),
      };
    } catch (err) {
      v3.append(el('div', { class: 'warning', text: `The 3D view could not be shown: ${err.message}` }));
      console.error(err);
    }
    if (measures.length) colourLegend(slices.legend, measures[0]);
    slices.setPlane('xy');
    ws.slice = () => Object.assign({}, slices.drawn);
    ws.setSlice = (plane, index) => {
      slices.setPlane(plane, index);
      return Object.assign({}, slices.drawn);
    };
    ws.setMeasure = (key) => slices.setMeasure(key);
    ws.setPathShown = (on) => {
      slices.state.path = on;
      slices.draw();
    };
    ws.sliceCanvas = slices.canvas;
    const libs = D.libraries || {};
    app.append(el('footer', {}, `Written by cpmsim. 3D: three.js ${libs.three || ''} (MIT licence), inlined; the file needs no network.`));
  }


  // ---- design report (schema "cpmsim-design-report/1") ----------------------------------------
  // The Pareto front of design --report: D.design is the document of design --json, D.units the
  // unit of each varied key and objective. One SVG scatter per pair of objectives (with a single
  // objective, the objective against each key), the front's members and the scenario's own
  // design; pointing at a member shows its design and highlights it everywhere. D.chosen, when
  // not null: one member's usable workspace, drawn by workspaceFigures and SliceView above.

  const FRONT_COLOR = '#1d4ed8';
  const BASELINE_COLOR = '#dc2626';
  const CHOSEN_COLOR = '#f59e0b';

  function unitText(u) {
    return u === 'm^3' ? 'm³' : u || '';
  }

  // "peak_force [N]", "min_singularity" (a ratio has no unit).
  function withUnit(name) {
    const u = unitText(D.units[name]);
    return u ? `${name} [${u}]` : name;
  }

  function valueText(name, v) {
    const u = unitText(D.units[name]);
    return `${fmt(v, 6)}${u ? ' ' + u : ''}`;
  }

  // A member's design and objectives in one line (the tooltips and the table's title).
  function memberText(G, label, m) {
    const keys = G.vary.map((v) => `${v.key} = ${valueText(v.key, m.design[v.key])}`).join(', ');
    const objs = G.objectives.map((o) => `${o.name} = ${valueText(o.name, m.objectives[o.name])}`).join(', ');
    return `${label}: ${keys}; ${objs}`;
  }

  function designSettings(G) {
    const sense = (o) => (o.sense === 'max' ? 'maximised' : 'minimised');
    const b = G.baseline;
    const rows = [
      ['algorithm', G.algorithm === 'nsga2' ? 'NSGA-II (pagmo)' : 'particle swarm, pso_gen (pagmo): a single objective', 'algorithm'],
      ['search', `${G.population} designs × ${G.generations} generations, seed ${G.seed}: ${G.evaluations} evaluations`, 'search'],
      ['varied keys', G.vary.map((v) => `${v.key} ∈ [${fmt(v.min, 6)}, ${fmt(v.max, 6)}]${unitText(D.units[v.key]) ? ' ' + unitText(D.units[v.key]) : ''}`).join('; '), 'vary'],
      ['objectives', G.objectives.map((o) => `${withUnit(o.name)} ${sense(o)}`).join('; '), 'objectives'],
      ['constraint', `the task path inside the usable workspace at every step: every limb's |sin(th_i1 − th_i2)| ≥ ${fmt(G.margin, 4)}, the sliders within their strokes`, 'constraint'],
      ['workspace volume', `grid of ${fmt(G.resolution, 4)} m, boundary cubes bisected ${G.refine} times`, 'grid'],
      ['link masses', G.link1_density == null && G.link2_density == null ? 'as the scenario gives them, or varied' :
        [['m1', 'L1', G.link1_density], ['m2', 'L2', G.link2_density]].filter((d) => d[2] != null).map((d) => `${d[0]} = ${fmt(d[2], 7)} kg/m × ${d[1]}`).join('; ') + ' in every design', 'densities'],
      ['front', `${G.front.length} non-dominated feasible design(s)`, 'front'],
      ['the scenario\'s design', !b.feasible ? `infeasible: ${fmt(100 * b.violation, 3)}% of the path outside the usable workspace` :
        b.on_front ? 'on the front (no front design dominates it)' : `dominated by ${b.dominated_by} front design(s)`, 'baseline'],
    ];
    const table = el('table', { class: 'metrics figures', 'data-table': 'design-settings' });
    const body = el('tbody');
    for (const [name, text, key] of rows) body.append(el('tr', { 'data-figure': key }, el('th', { text: name }), el('td', { text })));
    table.append(body);
    return el('div', { class: 'table-wrap' }, table);
  }

  // One scatter of the members: `xName` against `yName` (objectives or keys; `xOf`/`yOf` read a
  // member's value). The better end of each objective is said on its axis.
  function designScatter(G, spec, hover) {
    const W = 560, H = 400, padL = 78, padR = 16, padT = 26, padB = 58;
    const box = el('div', { class: 'scatter-box', 'data-plot': spec.id });
    box.append(el('h3', { text: `${spec.yName} against ${spec.xName}` }));
    const svg = svgEl('svg', { viewBox: `0 0 ${W} ${H}`, width: '100%', role: 'img', 'data-plot': spec.id });
    const members = G.front.map((m, i) => ({ label: `front_${String(i).padStart(3, '0')}`, index: i, m, x: spec.xOf(m), y: spec.yOf(m) }));
    const b = G.baseline;
    const base = b.feasible && spec.xOf(b) != null && spec.yOf(b) != null ? { label: 'scenario', m: b, x: spec.xOf(b), y: spec.yOf(b) } : null;
    const all = members.concat(base ? [base] : []).filter((p) => p.x != null && p.y != null);
    const span = (v) => {
      let lo = Math.min(...v), hi = Math.max(...v);
      if (!(hi > lo)) [lo, hi] = lo === 0 ? [-1, 1] : [lo - 0.05 * Math.abs(lo), hi + 0.05 * Math.abs(hi)];
      const pad = 0.06 * (hi - lo);
      return [lo - pad, hi + pad];
    };
    const drawn = { id: spec.id, x: spec.xName, y: spec.yName, members: 0, baseline: false, chosen: null, points: [] };
    if (all.length > 0) {
      const [x0, x1] = span(all.map((p) => p.x));
      const [y0, y1] = span(all.map((p) => p.y));
      const X = (v) => padL + ((W - padL - padR) * (v - x0)) / (x1 - x0);
      const Y = (v) => H - padB - ((H - padT - padB) * (v - y0)) / (y1 - y0);
      const text = (x, y, t, a, extra = {}) => {
        const tx = svgEl('text', Object.assign({ x, y, 'text-anchor': a, 'font-size': 12, fill: 'currentColor' }, extra));
        tx.textContent = t;
        svg.append(tx);
        return tx;
      };
      svg.append(svgEl('rect', { x: padL, y: padT, width: W - padL - padR, height: H - padT - padB, fill: 'none', stroke: '#d1d5db' }));
      for (const v of niceTicks(x0, x1, 5)) {
        svg.append(svgEl('line', { x1: X(v), y1: H - padB, x2: X(v), y2: H - padB + 5, stroke: 'currentColor' }));
        text(X(v), H - padB + 18, fmt(v, 4), 'middle');
      }
      for (const v of niceTicks(y0, y1, 5)) {
        svg.append(svgEl('line', { x1: padL - 5, y1: Y(v), x2: padL, y2: Y(v), stroke: 'currentColor' }));
        text(padL - 8, Y(v) + 4, fmt(v, 4), 'end');
      }
      text((padL + W - padR) / 2, H - 10, spec.xLabel, 'middle', { 'data-axis': 'x' });
      text(14, (padT + H - padB) / 2, spec.yLabel, 'middle', { 'data-axis': 'y', transform: `rotate(-90 14 ${(padT + H - padB) / 2})` });
      for (const p of members) {
        if (p.x == null || p.y == null) continue;
        const c = svgEl('circle', { cx: X(p.x), cy: Y(p.y), r: 5, fill: FRONT_COLOR, 'fill-opacity': 0.75, stroke: '#fff', 'data-member': p.index });
        const t = svgEl('title', {});
        t.textContent = memberText(G, p.label, p.m);
        c.append(t);
        c.addEventListener('mouseenter', () => hover(p.index));
        c.addEventListener('mouseleave', () => hover(null));
        if (D.chosen && D.chosen.member === p.index) {
          svg.append(svgEl('circle', { cx: X(p.x), cy: Y(p.y), r: 9, fill: 'none', stroke: CHOSEN_COLOR, 'stroke-width': 2.5, 'data-chosen': p.index }));
          drawn.chosen = p.index;
        }
        svg.append(c);
        drawn.members++;
        drawn.points.push({ member: p.index, x: p.x, y: p.y, cx: X(p.x), cy: Y(p.y) });
      }
      if (base) {
        const cx = X(base.x), cy = Y(base.y), r = 7;
        const d = svgEl('path', { d: `M${cx} ${cy - r}L${cx + r} ${cy}L${cx} ${cy + r}L${cx - r} ${cy}Z`, fill: BASELINE_COLOR, 'fill-opacity': 0.85, stroke: '#fff', 'data-member': 'scenario' });
        const t = svgEl('title', {});
        t.textContent = memberText(G, 'the scenario\'s design', base.m);
        d.append(t);
        d.addEventListener('mouseenter', () => hover('scenario'));
        d.addEventListener('mouseleave', () => hover(null));
        svg.append(d);
        drawn.baseline = true;
        drawn.points.push({ member: 'scenario', x: base.x, y: base.y, cx, cy });
      }
    }
    box.append(svg);
    return { box, drawn };
  }

  function designMembersTable(G, hover) {
    const t = el('table', { class: 'metrics', 'data-table': 'design-front' });
    const head = el('tr', {}, el('th', { text: 'member' }),
      ...G.vary.map((v) => el('th', { text: withUnit(v.key) })),
      ...G.objectives.map((o) => el('th', { text: `${withUnit(o.name)} (${o.sense})` })));
    t.append(el('thead', {}, head));
    const body = el('tbody');
    const row = (label, key, m, marker) => {
      const tr = el('tr', { 'data-member': key, title: memberText(G, label, m) },
        el('td', {}, el('span', { class: 'swatch', style: `background:${marker}` }), label),
        ...G.vary.map((v) => el('td', { text: fmt(m.design[v.key], 6), 'data-key': v.key })),
        ...G.objectives.map((o) => el('td', { text: m.objectives[o.name] == null ? '–' : fmt(m.objectives[o.name], 6), 'data-objective': o.name })));
      tr.addEventListener('mouseenter', () => hover(key));
      tr.addEventListener('mouseleave', () => hover(null));
      body.append(tr);
    };
    G.front.forEach((m, i) => row(`front_${String(i).padStart(3, '0')}${D.chosen && D.chosen.member === i ? ' (its workspace below)' : ''}`, String(i), m, FRONT_COLOR));
    const b = G.baseline;
    row(b.feasible ? 'scenario' : 'scenario (infeasible)', 'scenario', b, BASELINE_COLOR);
    t.append(body);
    return el('div', { class: 'table-wrap' }, t);
  }

  // The chosen member's usable workspace (D.chosen.workspace: the keys of workspace_report_data),
  // drawn by the workspace page's own figures table and slices.
  function designWorkspaceSection(G) {
    const C = D.chosen;
    const WD = C.workspace;
    const W = WD.workspace;
    const keys = G.vary.map((v) => `${v.key} = ${valueText(v.key, C.design[v.key])}`).join(', ');
    const objs = G.objectives.map((o) => `${o.name} = ${valueText(o.name, C.objectives[o.name])}`).join(', ');
    const sec = section('design-workspace', `The chosen design's workspace: ${C.label}`,
      `The usable workspace of ${C.label} (ringed in the plots), as cpmsim workspace computes it for that member's scenario ` +
      `(--scenario-out writes it as ${C.label}.toml) on a grid of ${fmt(W.resolution, 4)} m at the search's margin ${fmt(W.margin, 4)}, boundary cubes bisected ${W.refine} times. ` +
      'Another member: --choose N, or cpmsim workspace --report on its scenario (with the 3D view).');
    sec.append(el('p', { 'data-chosen': String(C.member) },
      el('strong', { text: `${C.label}` }), ` (${C.rule}): ${keys}; ${objs}.`));
    const pts = workspacePoints(WD);
    const measures = workspaceMeasures(pts);
    sec.append(workspaceFigures(WD));
    sec.append(el('h3', { text: 'Slices of its grid' }),
      el('p', { class: 'hint' }, 'One plane of cubes at a time, the usable ones coloured by the chosen measure, the rest grey; the task path (dashed) projected onto the plane. Pick the orientation, move the slider, point at a cube for its values.'));
    const slices = new SliceView(sec, pts, measures, {}, WD);
    if (measures.length) colourLegend(slices.legend, measures[0]);
    slices.setPlane('xy');
    R.design.workspace = {
      member: C.member,
      label: C.label,
      points: pts,
      measures: measures.map((m) => ({ key: m.key, lo: m.lo, hi: m.hi, log: m.log })),
      slice: () => Object.assign({}, slices.drawn),
      setSlice: (plane, index) => {
        slices.setPlane(plane, index);
        return Object.assign({}, slices.drawn);
      },
      setMeasure: (key) => slices.setMeasure(key),
      setPathShown: (on) => {
        slices.state.path = on;
        slices.draw();
      },
      sliceCanvas: slices.canvas,
    };
  }

  function buildDesign() {
    const G = D.design;
    const app = document.getElementById('app');
    app.append(el('h1', { text: D.title }));
    if (D.description) app.append(el('div', { class: 'subtitle', text: D.description }));
    if (D.command) {
      app.append(el('div', { class: 'subtitle', 'data-provenance': '' }, `cpmsim ${D.tool_version}: `, el('code', { text: D.command })));
    }
    const toc = el('nav', { class: 'toc' });
    app.append(toc);
    for (const [id, text] of [['design-settings', 'The search'], ['design-plots', 'The front'], ['design-members', 'Its members']]
      .concat(D.chosen ? [['design-workspace', `${D.chosen.label}'s workspace`]] : [])) toc.append(el('a', { href: '#' + id, text }));
    if (G.front.length === 0) app.append(el('div', { class: 'warning', text: 'No feasible design was found: the front is empty (exit 4).' }));
    if (!G.baseline.feasible) {
      app.append(el('div', { class: 'warning', text: `The scenario's own design is infeasible (${fmt(100 * G.baseline.violation, 3)}% of its path outside the usable workspace): it is not drawn.` }));
    }
    for (const w of G.warnings || []) app.append(el('div', { class: 'warning', text: w }));
    const st = section('design-settings', 'The search',
      'The Pareto front holds the designs that no other design found beats on every objective at once; a design whose path leaves the usable workspace is infeasible and never on it.');
    st.append(designSettings(G));
    const better = (o, axis) => {
      const up = o.sense === 'max';
      return `${withUnit(o.name)}, ${up ? 'maximised' : 'minimised'} (better ${axis === 'x' ? (up ? '→' : '←') : (up ? '↑' : '↓')})`;
    };
    const specs = [];
    const objs = G.objectives;
    if (objs.length >= 2) {
      for (let i = 0; i < objs.length; i++) {
        for (let j = i + 1; j < objs.length; j++) {
          specs.push({ id: `${objs[i].name}|${objs[j].name}`, xName: objs[i].name, yName: objs[j].name, xLabel: better(objs[i], 'x'), yLabel: better(objs[j], 'y'),
            xOf: (m) => m.objectives[objs[i].name], yOf: (m) => m.objectives[objs[j].name] });
        }
      }
    } else {
      for (const v of G.vary) {
        specs.push({ id: `${v.key}|${objs[0].name}`, xName: v.key, yName: objs[0].name, xLabel: withUnit(v.key), yLabel: better(objs[0], 'y'),
          xOf: (m) => m.design[v.key], yOf: (m) => m.objectives[objs[0].name] });
      }
    }
    const pl = section('design-plots', 'The front',
      objs.length >= 2
        ? `Each pair of objectives: the front's ${G.front.length} design(s) (blue dots) and the scenario's own design (red diamond)${D.chosen ? `; ${D.chosen.label}, whose workspace is drawn below, ringed` : ''}. Each axis says whether its objective is maximised or minimised and which way is better. Point at a design for its keys and objectives.`
        : `One objective: the best design found (blue) and the scenario's own (red diamond), against each varied key. Point at a design for its keys and objective.`);
    const grid = el('div', { class: 'grid two' });
    pl.append(grid);
    const plots = [];
    const rows = () => Array.from(document.querySelectorAll('[data-table="design-front"] tr[data-member]'));
    const hover = (key) => {
      const k = key == null ? null : String(key);
      for (const c of document.querySelectorAll('svg[data-plot] [data-member]')) {
        const on = k != null && c.getAttribute('data-member') === k;
        c.setAttribute('stroke', on ? '#111827' : '#fff');
        c.setAttribute('stroke-width', on ? 2.5 : 1);
      }
      for (const tr of rows()) tr.classList.toggle('chosen', k != null && tr.getAttribute('data-member') === k);
      R.design.hovered = k;
    };
    R.design = { plots, hovered: null, hover };
    for (const spec of specs) {
      const { box, drawn } = designScatter(G, spec, hover);
      grid.append(box);
      plots.push(drawn);
    }
    const mt = section('design-members', 'Its members',
      `The front, by its first objective (${objs[0].name}), best first, then the scenario's own design; 6 significant digits (the JSON and CSV outputs have them all). Point at a row to find the design in the plots.`);
    mt.append(designMembersTable(G, hover));
    if (D.chosen) designWorkspaceSection(G);
    app.append(el('footer', {}, 'Written by cpmsim. The plots are SVG and canvas drawn by the page itself: the file needs no library and no network.'));
  }

  if (String(D.schema).startsWith('cpmsim-workspace-report/')) buildWorkspace();
  else if (String(D.schema).startsWith('cpmsim-design-report/')) buildDesign();
  else build();
  // Ready once the plots and both 3D views have drawn (uPlot commits in a microtask, three.js
  // renders in the next animation frame).
  requestAnimationFrame(() => requestAnimationFrame(() => (R.ready = true)));
})();
