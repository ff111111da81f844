// Unit tests of the explorer's engine (node --test explorer/test/), on the scripts the
// build writes: EXPLORER_BUILD is the folder of microscope_support.book.explorer
// (tests/test_explorer.py sets it). The agreement with the library itself is checked in
// Chromium by tests/test_explorer.py; these check the engine's own pieces against
// independent formulas.
"use strict";

const test = require("node:test");
const assert = require("node:assert/strict");
const fs = require("node:fs");
const path = require("node:path");

const build = process.env.EXPLORER_BUILD;
if (!build) throw new Error("set EXPLORER_BUILD to the folder written by `python -m microscope_support.book.explorer`");
const mlMatrix = require(path.resolve(__dirname, "..", "node_modules", "ml-matrix"));
const model = require(path.join(build, "model.js"));
const dataSource = fs.readFileSync(path.join(build, "data.js"), "utf8");
const data = JSON.parse(dataSource.slice(dataSource.indexOf("=") + 1).trim().replace(/;$/, ""));
const createMicroscopeExplorer = require(path.join(build, "engine.js"));
const explorer = createMicroscopeExplorer(mlMatrix, model, data);

function close(actual, expected, relative, message) {
  const scale = Math.max(Math.abs(expected), 1e-300);
  assert.ok(Math.abs(actual - expected) <= relative * scale, `${message}: ${actual} vs ${expected} (relative ${relative})`);
}

// Adams's STEP (loads.adams_step), written out again
function step(x, x0, h0, x1, h1) {
  const d = Math.min(Math.max((x - x0) / (x1 - x0), 0), 1);
  return h0 + (h1 - h0) * d * d * (3 - 2 * d);
}

test("the load's piecewise cubic equals eq. 2.1.1's STEP terms", () => {
  const {breaks, coefficients, initial} = createMicroscopeExplorer.loadSegments(data.load.terms);
  assert.deepEqual(breaks, [0, 4, 5, 5.01]);
  assert.equal(initial, 0);
  for (let t = 0; t < 7; t += 0.0137) {
    let k = 0;
    while (k + 1 < breaks.length && breaks[k + 1] <= t) k++;
    const tau = t - breaks[k], c = coefficients[k];
    const cubic = c[0] + tau * (c[1] + tau * (c[2] + tau * c[3]));
    const direct = data.load.terms.reduce((s, [sign, x0, h0, x1, h1]) => s + sign * step(t, x0, h0, x1, h1), 0);
    assert.ok(Math.abs(cubic - direct) < 1e-12, `t = ${t}: ${cubic} vs ${direct}`);
  }
});

test("eq. 1.4.1: the envelope of the first mode is 2 % at the settling time", () => {
  for (const [wn, zeta] of [[19.1, 0.0245], [6.0, 0.3], [100, 0.9]]) {
    const ts = createMicroscopeExplorer.settlingTimeEq141(wn, zeta);
    close(Math.exp(-zeta * wn * ts) / Math.sqrt(1 - zeta * zeta), 0.02, 1e-12, "envelope at t_s");
  }
});

test("the generated mass matrix is symmetric and positive definite in every configuration", () => {
  const d = explorer.design({}, "literal");
  for (const c of Object.keys(data.configurations)) {
    const m = explorer.assemble(d, Number(c), null);
    const n = m.n;
    const rows = [];
    for (let i = 0; i < n; i++) {
      rows.push(Array.from(m.mass.subarray(i * n, (i + 1) * n)));
      for (let j = 0; j < n; j++) close(m.mass[i * n + j], m.mass[j * n + i], 1e-12, `M[${i}][${j}]`);
    }
    const evd = new mlMatrix.EigenvalueDecomposition(new mlMatrix.Matrix(rows), {assumeSymmetric: true});
    assert.ok(Math.min(...evd.realEigenvalues) > 0, `configuration ${c}: M not positive definite`);
  }
});

test("the damper's extended mass matrix adds m2 at the Yoke's centre of mass", () => {
  // M_ext[:12, :12] = M + m2 J^T J with J the Yoke CoM's Jacobian (damper/derivation.py)
  const d = explorer.design({}, "literal");
  const bare = explorer.assemble(d, 4, null);
  const m2 = 3.22;
  const ext = explorer.assemble(d, 4, {m2_kg: m2, f2_hz: 2.8, zeta2: 0.29});
  const yoke = data.points.indexOf("CoM Yoke");
  const n = ext.n, ns = bare.n;
  assert.equal(n, ns + 2);
  for (let i = 0; i < ns; i++) {
    for (let j = 0; j < ns; j++) {
      let jtj = 0;
      for (let r = 0; r < 3; r++) jtj += bare.jac[(yoke * 3 + r) * ns + i] * bare.jac[(yoke * 3 + r) * ns + j];
      close(ext.mass[i * n + j], bare.mass[i * ns + j] + m2 * jtj, 1e-12, `M_ext[${i}][${j}]`);
    }
  }
  // the damper's own block is m2 times the identity (orthonormal directions)
  close(ext.mass[ns * n + ns], m2, 1e-12, "m2 block");
  assert.ok(Math.abs(ext.mass[ns * n + ns + 1]) < 1e-12);
});

test("static deflection: the microscope's displacement along the force under K^-1 J^T F", () => {
  const r = explorer.evaluate({}, 4, {exact: false});
  const d = explorer.design({}, "literal");
  const m = explorer.assemble(d, 4, null);
  const mic = data.points.indexOf("Microscope");
  const force = [d.Fx, d.Fy, d.Fz];
  const norm = Math.hypot(...force);
  let along = 0;
  for (let r3 = 0; r3 < 3; r3++) {
    for (let j = 0; j < m.n; j++) {
      let q = 0;
      for (let s = 0; s < 3; s++) q += m.jac[(mic * 3 + s) * m.n + j] * force[s];
      along += (force[r3] / norm) * m.jac[(mic * 3 + r3) * m.n + j] * q / m.stiffness[j];
    }
  }
  close(r.static_deflection_mm, along * 1e3, 1e-12, "static deflection");
});

test("the release response: held quasi-statically before the release, settles after it", () => {
  const r = explorer.evaluate({}, 4, {response: true});
  const {time_s: t, displacement_mm: x} = r.response;
  // the 4 s ramp is slow beside the 3 Hz first mode: at 4.98 s (held since 4 s) the microscope
  // sits at the static deflection (the load factor is -1 there, so the sign is opposite)
  const held = t.findIndex((time) => time >= 4.98);
  close(Math.abs(x[held]), Math.abs(r.static_deflection_mm), 0.02, "held displacement");
  assert.ok(Math.abs(x[x.length - 1]) < 0.02 * Math.abs(r.static_deflection_mm), "not settled at 20 s");
  // the measured settling time lies within a few steps of eq. 1.4.1 for this single dominant mode
  assert.ok(Math.abs(r.settling_time_measured_s - r.settling_time_s) < 0.5,
            `${r.settling_time_measured_s} vs ${r.settling_time_s}`);
  // S = t_end mean |v| over the last 750 steps: compare with the plain sum of the response's velocity
  const v = r.response.velocity_mm_s;
  let sum = 0;
  for (let j = v.length - 750; j < v.length; j++) sum += Math.abs(v[j]) * 20;
  close(r.objective_s_mm, sum / 750, 1e-12, "S from the response");
});

test("a damper of zero mass is the bare stand; Table 5.3's damper shortens the settling time", () => {
  const bare = explorer.evaluate({}, 4, {});
  const zero = explorer.evaluate({}, 4, {damper: {m2_kg: 0, f2_hz: 2.8, zeta2: 0.29}});
  assert.equal(zero.first_frequency_hz, bare.first_frequency_hz);
  assert.equal(zero.objective_s_mm, bare.objective_s_mm);
  const damped = explorer.evaluate({}, 4, {damper: data.damper.table_5_3});
  assert.ok(damped.settling_time_measured_s < 0.5 * bare.settling_time_measured_s);
  assert.equal(damped.static_deflection_mm, bare.static_deflection_mm);
  assert.ok(damped.modes.length > bare.modes.length, "the damper adds modes");
});

test("bad input is refused with the variable and its allowed range", () => {
  assert.throws(() => explorer.evaluate({TBy: -5}, 4), (e) => e.name === "DesignError" && e.variable === "TBy" &&
                /TBy/.test(e.message) && /allowed: TBy > 0/.test(e.message));
  assert.throws(() => explorer.evaluate({CoM3: 1.5}, 4), (e) => /CoM3/.test(e.message) && /0 <= CoM3 <= 1/.test(e.message));
  assert.throws(() => explorer.evaluate({M3: NaN}, 4), (e) => /M3/.test(e.message));
  assert.throws(() => explorer.evaluate({NotAName: 1}, 4), (e) => /NotAName/.test(e.message));
  assert.throws(() => explorer.evaluate({"1-Iyy": 100}, 4), (e) => /triangle inequality/.test(e.message));
  assert.throws(() => explorer.evaluate({}, 7), (e) => /configuration 7/.test(e.message));
  assert.throws(() => explorer.evaluate({Fx: 0, Fy: 0, Fz: 0}, 4), (e) => e.name === "ValidityError" &&
                e.findings[0].kind === "zero_force" && /allowed: a non-zero force/.test(e.message));
  assert.throws(() => explorer.evaluate({}, 4, {damper: {m2_kg: -1, f2_hz: 2, zeta2: 0.1}}), (e) => /m2_kg/.test(e.message));
  assert.throws(() => explorer.evaluate({M3: 1e-12, "3-Ixx": 1e-12, "3-Iyy": 1e-12, "3-Izz": 1e-12, M4: 1e6}, 4), (e) => e.name === "ModelError" && /mass matrix/.test(e.message));
});

test("warnings in words: outside the practical range, undamped, beyond the small-angle limit", () => {
  const practical = explorer.evaluate({TBy: 20000}, 4, {exact: false});
  assert.ok(practical.warnings.some((w) => w.kind === "practical_range" && /TBy/.test(w.message)));
  const undamped = explorer.evaluate(Object.fromEntries(data.damping_names.map((n) => [n, 0])), 4, {});
  assert.equal(undamped.settling_time_s, Infinity);
  assert.ok(undamped.warnings.some((w) => w.kind === "undamped"));
  assert.equal(undamped.settling_time_measured_s, Infinity);
  const slow = explorer.evaluate(Object.fromEntries(data.damping_names.map((n) => [n, 5])), 4, {});
  assert.ok(slow.warnings.some((w) => w.kind === "not_settled_in_window" && /S's window/.test(w.message)));
  assert.ok(slow.settling_time_measured_s > 20, "the exact response is followed past the 20 s window");
  assert.ok(Number.isFinite(slow.settling_time_measured_s));
  const soft = explorer.evaluate({TBy: 10, TCy: 10}, 4, {response: true});
  const linear = soft.warnings.find((w) => w.kind === "linear_range");
  assert.ok(linear && linear.severity === "error" && /allowed for this design/.test(linear.message));
  assert.equal(soft.static_deflection_mm, null);
  assert.equal(soft.objective_s_mm, null);
  assert.equal(soft.response, undefined);
  assert.ok(Number.isFinite(soft.first_frequency_hz) && soft.settling_time_measured_s !== null);
  const thesis = explorer.evaluate({}, 4, {});
  assert.deepEqual(thesis.warnings, []);
});

test("mode shapes: numbered as the Adams list, unit largest coordinate, the points move with the Jacobians", () => {
  const r = explorer.evaluate({}, 4, {modeShapes: true, exact: false});
  const shapes = r.mode_shapes.modes;
  assert.ok(shapes.length >= 10);
  for (const s of shapes) {
    const mode = r.modes.find((m) => m.mode === s.mode);
    assert.ok(mode, "every underdamped shape has its Adams mode number");
    close(mode.undamped_natural_frequency_hz, s.frequency_hz, 1e-12, "frequency of the shape");
    const sizes = s.coordinates_re.map((x, i) => Math.hypot(x, s.coordinates_im[i]));
    close(Math.max(...sizes), 1, 1e-12, "largest coordinate");
  }
  // the first mode of configuration 4 moves the microscope horizontally (thesis section 2.2)
  const mic = data.points.indexOf("Microscope");
  const first = shapes.find((s) => s.mode === r.modes.find((m) => m.imag_hz > 0).mode);
  const [ux, uy, uz] = first.points[mic].map(([a, b]) => Math.hypot(a, b));
  assert.ok(Math.hypot(ux, uz) > 10 * uy, `horizontal ${Math.hypot(ux, uz)} vs vertical ${uy}`);
});

test("Python's number format", () => {
  const g = createMicroscopeExplorer.pyG;
  assert.equal(g(0.123456, 3), "0.123");
  assert.equal(g(1234.5, 3), "1.23e+03");
  assert.equal(g(1e-5, 3), "1e-05");
  assert.equal(g(14.99, 4), "14.99");
  assert.equal(g(-10, 4), "-10");
  assert.equal(g(278000, 6), "278000");
  assert.equal(g(9.9996, 4), "10");
});

test("the microscope's inertias must satisfy the triangle inequality too", () => {
  assert.throws(() => explorer.evaluate({mic_inertia_ratio_x: 5}, 4), (e) => /microscope/.test(e.message) && /triangle/.test(e.message));
  assert.ok(explorer.evaluate({mic_inertia_ratio_x: 1.5}, 4, {exact: false}).first_frequency_hz > 0);
});
