// The stand's linear model in the browser: the same computation as the library's
// microscope_support.evaluate (dynamics/evaluation.py, dynamics/analysis.py,
// dynamics/engine.py release_objective_s_mm, dynamics/settling.py "measured") on the
// matrices generated from the sympy derivation (model/codegen.py javascript_model_source).
//
// A plain script (no module syntax: a page opened from file:// cannot load ES modules):
// in the browser it defines createMicroscopeExplorer on the global object; in Node it is
// module.exports. The page's own script (explorer.js) calls it with ml-matrix, the
// generated model and the data (design variables, configurations, load, limits).
(function (root, factory) {
  if (typeof module === "object" && module.exports) {
    module.exports = factory();
  } else {
    root.createMicroscopeExplorer = factory();
  }
})(typeof globalThis !== "undefined" ? globalThis : this, function () {
  "use strict";

  const TWO_PI = 2 * Math.PI;

  /** A design the model refuses: the message names the variable and its allowed range. */
  class DesignError extends Error {
    constructor(message, variable) {
      super(message);
      this.name = "DesignError";
      this.variable = variable === undefined ? null : variable;
    }
  }

  /** The design is outside what the linear model can answer (validity.ValidityError). */
  class ValidityError extends DesignError {
    constructor(findings) {
      super(findings.map((f) => f.message).join("; "), (findings[0].variables || [])[0]);
      this.name = "ValidityError";
      this.findings = findings;
    }
  }

  /** Matrices the model cannot analyse in double precision (analysis.ModelError). */
  class ModelError extends DesignError {
    constructor(message) {
      super(message);
      this.name = "ModelError";
    }
  }

  /** Python's format(value, f".{precision}g"). */
  function pyG(value, precision) {
    if (Number.isNaN(value)) return "nan";
    if (!Number.isFinite(value)) return value > 0 ? "inf" : "-inf";
    if (value === 0) return Object.is(value, -0) ? "-0" : "0";
    const strip = (text) => (text.includes(".") ? text.replace(/0+$/, "").replace(/\.$/, "") : text);
    const [mantissa, exponentText] = value.toExponential(precision - 1).split("e");
    const exponent = Number(exponentText);
    if (exponent < -4 || exponent >= precision) {
      return `${strip(mantissa)}e${exponent < 0 ? "-" : "+"}${String(Math.abs(exponent)).padStart(2, "0")}`;
    }
    return strip(value.toFixed(Math.max(0, precision - 1 - exponent)));
  }

  function formatNumber(value) {
    return pyG(value, 6);
  }

  // ------------------------------------------------------------------ the load (loads.py)
  /** Piecewise-cubic form of a sum of Adams STEP terms (StepLoad.segments). */
  function loadSegments(terms) {
    const set = new Set();
    for (const [, x0, , x1] of terms) { set.add(x0); set.add(x1); }
    const breaks = Array.from(set).sort((a, b) => a - b);
    const coefficients = breaks.map(() => [0, 0, 0, 0]);
    breaks.forEach((start, k) => {
      const end = k + 1 < breaks.length ? breaks[k + 1] : Infinity;
      for (const [sign, x0, h0, x1, h1] of terms) {
        const c = coefficients[k];
        if (end <= x0) c[0] += sign * h0;
        else if (start >= x1) c[0] += sign * h1;
        else {
          const width = x1 - x0, dh = h1 - h0, s = start - x0;
          const a2 = 3 * dh / width ** 2, a3 = -2 * dh / width ** 3;
          c[0] += sign * (h0 + a2 * s ** 2 + a3 * s ** 3);
          c[1] += sign * (2 * a2 * s + 3 * a3 * s ** 2);
          c[2] += sign * (a2 + 3 * a3 * s);
          c[3] += sign * a3;
        }
      }
    });
    const initial = terms.reduce((sum, [sign, , h0]) => sum + sign * h0, 0);
    return {breaks, coefficients, initial};
  }

  function cubicDerivatives(cf, tau) {
    return [cf[0] + tau * (cf[1] + tau * (cf[2] + tau * cf[3])),
            cf[1] + tau * (2 * cf[2] + 3 * cf[3] * tau),
            2 * cf[2] + 6 * cf[3] * tau,
            6 * cf[3]];
  }

  // --------------------------------------------------------- eigenvalues (analysis.py)
  /**
   * analysis.passive_eigenvalues: a positive real part within PASSIVE_TOLERANCE of the
   * largest |lambda| is rounding (0 for a complex eigenvalue, sign flipped for a real one).
   */
  function passiveEigenvalues(re, im, tolerance) {
    const n = re.length;
    let scale = 0;
    for (let i = 0; i < n; i++) {
      if (!Number.isFinite(re[i]) || !Number.isFinite(im[i])) {
        throw new ModelError("the eigenvalues of the design's state matrix are not finite: the design " +
                             "cannot be analysed in double precision");
      }
      scale = Math.max(scale, Math.hypot(re[i], im[i]));
    }
    const out = Float64Array.from(re);
    for (let i = 0; i < n; i++) {
      if (out[i] > tolerance * scale) {
        throw new ModelError(`an eigenvalue of the passive stand has the real part +${formatNumber(out[i])} 1/s ` +
                             "(a mode that would grow): the design's matrices are too badly scaled to be " +
                             "analysed in double precision");
      }
      if (out[i] > 0) {
        const real = Math.abs(im[i]) <= 1e-9 * Math.max(1, Math.hypot(out[i], im[i]));
        out[i] = real ? -out[i] : 0;
      }
    }
    return out;
  }

  /** analysis.modal_properties: modes sorted by undamped natural frequency. */
  function modalProperties(re, im) {
    const modes = [];
    const reals = [];
    for (let i = 0; i < re.length; i++) {
      const size = Math.hypot(re[i], im[i]);
      if (im[i] > 1e-9 * Math.max(1, size)) {
        modes.push({wn: size, zeta: -re[i] / size, wd: im[i], re: re[i], im: im[i]});
      } else if (Math.abs(im[i]) <= 1e-9 * Math.max(1, size)) {
        reals.push(Math.abs(re[i]));
      }
    }
    reals.sort((a, b) => a - b);
    for (let k = 0; k + 1 < reals.length; k += 2) {
      const wn = Math.sqrt(reals[k] * reals[k + 1]);
      modes.push({wn, zeta: (reals[k] + reals[k + 1]) / (2 * wn), wd: 0, re: -reals[k], im: 0});
    }
    // numpy's argsort (quicksort, not stable) on distinct values: ties do not occur in practice
    modes.sort((a, b) => a.wn - b.wn);
    return modes;
  }

  /** Eq. 1.4.1 (metrics.settling_time). */
  function settlingTimeEq141(wn, zeta) {
    return -Math.log(0.02 * Math.sqrt(1 - zeta * zeta)) / (zeta * wn);
  }

  /**
   * Balance a square matrix by a diagonal similarity of powers of 2 (Parlett and Reinsch,
   * as LAPACK's dgebal does for numpy's eig): a = diag(scale) b diag(scale)^-1 with rows and
   * columns of b of comparable norms. Exact in floating point; the eigenvalues of the
   * badly scaled state matrix (stiffness 1e5 beside an identity) come out as accurately
   * as numpy's. Returns {rows (of b), scale}.
   */
  function balance(rows) {
    const n = rows.length;
    const scale = new Float64Array(n).fill(1);
    let done = false;
    while (!done) {
      done = true;
      for (let i = 0; i < n; i++) {
        let c = 0, r = 0;
        for (let j = 0; j < n; j++) {
          if (j === i) continue;
          c += Math.abs(rows[j][i]);
          r += Math.abs(rows[i][j]);
        }
        if (c === 0 || r === 0) continue;
        let g = r / 2, f = 1;
        const s = c + r;
        while (c < g) { f *= 2; c *= 4; }
        g = r * 2;
        while (c > g) { f /= 2; c /= 4; }
        if ((c + r) / f < 0.95 * s) {
          done = false;
          scale[i] *= f;
          for (let j = 0; j < n; j++) rows[i][j] /= f;
          for (let j = 0; j < n; j++) rows[j][i] *= f;
        }
      }
    }
    return {rows, scale};
  }

  // ------------------------------------------------------------------- the explorer
  function createMicroscopeExplorer(mlMatrix, model, data) {
    const {Matrix, EigenvalueDecomposition, LuDecomposition} = mlMatrix;
    const fns = model.functions;
    const names = data.parameter_names;
    const stiffnessNames = data.stiffness_names;
    const dampingNames = data.damping_names;
    const nPoints = data.points.length;
    const micIndex = data.points.indexOf("Microscope");
    const yokeIndex = data.points.indexOf("CoM Yoke");
    const variables = new Map(data.variables.map((v) => [v.name, v]));
    const limits = data.limits;
    const segments = loadSegments(data.load.terms);
    const releaseTime = segments.breaks[segments.breaks.length - 1];
    // the load's largest factor (at a breakpoint: each STEP blend is monotone), at least 1
    const peakLoad = Math.max(1, ...segments.coefficients.map((c) => Math.abs(c[0])));
    // settling.MAX_MEASURED_SAMPLES
    const MAX_MEASURED_SAMPLES = 200001;

    // ------------------------------------------------------------ checked designs
    function checkValue(name, value) {
      const v = variables.get(name);
      if (v === undefined) {
        throw new DesignError(`unknown design variable ${JSON.stringify(name)}`, name);
      }
      if (typeof value !== "number" || Number.isNaN(value)) {
        throw new DesignError(`design variable '${name}' must be a number; allowed: ${v.allowed.text}`, name);
      }
      const a = v.allowed;
      const low = a.low === null ? -Infinity : a.low;
      const high = a.high === null ? Infinity : a.high;
      if (!Number.isFinite(value)) {
        throw new DesignError(`design variable '${name}' = ${value} is not finite; allowed: ${a.text}`, name);
      }
      const ok = (a.low_open ? value > low : value >= low) && (a.high_open ? value < high : value <= high);
      if (!ok) {
        throw new DesignError(`design variable '${name}' = ${formatNumber(value)} is out of range; allowed: ${a.text}`,
                              name);
      }
      return value;
    }

    /** The design of a reading with ``values`` overriding it, checked as Design checks it. */
    function design(values, reading) {
      reading = reading || "literal";
      const base = data.readings[reading];
      if (base === undefined) {
        throw new DesignError(`reading ${JSON.stringify(reading)} is not one of ${JSON.stringify(Object.keys(data.readings))}`);
      }
      const out = Object.assign({}, base);
      for (const [name, value] of Object.entries(values || {})) {
        out[name] = checkValue(name, value);
      }
      // Design's checks of the principal inertias (design.py): the triangle inequality
      const repr = (x) => (Number.isInteger(x) && Math.abs(x) < 1e16 ? `${x}.0` : String(x));
      for (const body of ["1", "2", "3", "4"]) {
        const triple = ["Ixx", "Iyy", "Izz"].map((axis) => `${body}-${axis}`);
        const [a, b, c] = triple.map((name) => out[name]);
        for (const [big, s1, s2] of [[a, b, c], [b, a, c], [c, a, b]]) {
          if (big > s1 + s2 * (1 + 1e-12)) {
            throw new DesignError(`principal inertias of link ${body} {${triple.map((n) => `'${n}': ${repr(out[n])}`).join(", ")}} ` +
                                  "violate the triangle inequality (each must be <= the sum of the other two)", triple[0]);
          }
        }
      }
      const mic = [out.Imic * out.mic_inertia_ratio_x, out.Imic, out.Imic * out.mic_inertia_ratio_z];
      const largest = Math.max(...mic);
      if (largest > mic[0] + mic[1] + mic[2] - largest + 1e-12 * largest) {
        throw new DesignError(`principal inertias of the microscope (${mic.map(repr).join(", ")}) (Imic times ` +
                              "mic_inertia_ratio_x, 1, mic_inertia_ratio_z) violate the triangle inequality", "Imic");
      }
      return out;
    }

    function configurationAngles(configuration) {
      const angles = data.configurations[String(configuration)];
      if (angles === undefined) {
        throw new DesignError(`configuration ${JSON.stringify(configuration)} is not one of ` +
                              `${Object.keys(data.configurations).join(", ")} (Table 2.1)`);
      }
      return angles;
    }

    function checkDamper(damper) {
      if (!damper) return null;
      const m2 = damper.m2_kg, f2 = damper.f2_hz, zeta2 = damper.zeta2;
      for (const [name, value] of [["m2_kg", m2], ["f2_hz", f2], ["zeta2", zeta2]]) {
        if (typeof value !== "number" || !Number.isFinite(value)) {
          throw new DesignError(`${name} must be a finite number, got ${value}`, name);
        }
      }
      if (m2 < 0) throw new DesignError(`m2_kg = ${formatNumber(m2)} is out of range; allowed: m2_kg >= 0 kg (0 = no damper)`, "m2_kg");
      if (f2 <= 0) throw new DesignError(`f2_hz = ${formatNumber(f2)} is out of range; allowed: f2_hz > 0 Hz`, "f2_hz");
      if (zeta2 < 0) throw new DesignError(`zeta2 = ${formatNumber(zeta2)} is out of range; allowed: zeta2 >= 0`, "zeta2");
      return m2 === 0 ? null : {m2_kg: m2, f2_hz: f2, zeta2};
    }

    // ---------------------------------------------------------------- matrices
    /** model.matrices.stand_matrices, or stand_damper.damper_matrices with a damper. */
    function assemble(values, configuration, damper) {
      const angles = configurationAngles(configuration);
      const params = names.map((n) => (n in angles ? angles[n] : values[n]));
      const nStand = stiffnessNames.length;
      const jacStand = fns.point_jacobians(params);           // (3 * nPoints) x 12, row-major
      let n = nStand, mass, stiffness, damping;
      if (damper) {
        const d = data.damper.directions_in_yoke_frame;       // 3 x nd
        const nd = d[0].length;
        n = nStand + nd;
        mass = fns.extended_mass_matrix(params.concat([damper.m2_kg], d.flat()));
        const w2 = TWO_PI * damper.f2_hz;
        stiffness = stiffnessNames.map((s) => values[s]).concat(Array(nd).fill(damper.m2_kg * w2 * w2));
        damping = dampingNames.map((s) => values[s]).concat(Array(nd).fill(2 * damper.zeta2 * damper.m2_kg * w2));
      } else {
        mass = fns.mass_matrix(params);
        stiffness = stiffnessNames.map((s) => values[s]);
        damping = dampingNames.map((s) => values[s]);
      }
      // point Jacobians (nPoints, 3, n): the damper's coordinates do not move the points
      const jac = new Float64Array(nPoints * 3 * n);
      for (let r = 0; r < nPoints * 3; r++) {
        for (let j = 0; j < nStand; j++) jac[r * n + j] = jacStand[r * nStand + j];
      }
      return {n, nStand, params, mass, stiffness: Float64Array.from(stiffness), damping: Float64Array.from(damping), jac};
    }

    function checkMassMatrix(mass, n) {
      for (let i = 0; i < mass.length; i++) {
        if (!Number.isFinite(mass[i])) {
          throw new ModelError("the mass matrix has entries that are not finite: the masses, inertias or lengths " +
                               "of the design are too large for double precision");
        }
      }
      const rows = [];
      for (let i = 0; i < n; i++) rows.push(Array.from(mass.subarray(i * n, (i + 1) * n)));
      const evd = new EigenvalueDecomposition(new Matrix(rows), {assumeSymmetric: true});
      const ev = evd.realEigenvalues.map(Math.abs);
      const condition = Math.max(...ev) / Math.min(...ev);
      if (!(condition <= limits.max_mass_condition)) {
        throw new ModelError(`the mass matrix is singular to working precision: its condition number ` +
                             `${pyG(condition, 3)} exceeds ${limits.max_mass_condition.toExponential(0)}, i.e. the ` +
                             "masses, inertias and lengths of the design span too many orders of magnitude to be " +
                             "analysed in double precision");
      }
      const smallest = Math.min(...evd.realEigenvalues);
      return {condition, smallest};
    }

    /** analysis.state_matrix: x' = A x, x = (q, q'). */
    function stateMatrix(m) {
      const n = m.n;
      const rows = [];
      for (let i = 0; i < n; i++) rows.push(Array.from(m.mass.subarray(i * n, (i + 1) * n)));
      const kc = Matrix.zeros(n, 2 * n);
      for (let i = 0; i < n; i++) { kc.set(i, i, m.stiffness[i]); kc.set(i, n + i, m.damping[i]); }
      const lu = new LuDecomposition(new Matrix(rows));
      const minvKc = lu.solve(kc);
      const a = [];
      for (let i = 0; i < 2 * n; i++) a.push(new Array(2 * n).fill(0));
      for (let i = 0; i < n; i++) {
        a[i][n + i] = 1;
        for (let j = 0; j < 2 * n; j++) a[n + i][j] = -minvKc.get(i, j);
      }
      return {a, lu};
    }

    /** Eigenvalues and eigenvectors of the state matrix (balanced first, as numpy's eig). */
    function decompose(a) {
      const {rows, scale} = balance(a.map((row) => row.slice()));
      const evd = new EigenvalueDecomposition(new Matrix(rows));
      const w = evd.eigenvectorMatrix;
      for (let i = 0; i < scale.length; i++) {
        if (scale[i] !== 1) for (let j = 0; j < scale.length; j++) w.set(i, j, w.get(i, j) * scale[i]);
      }
      return {realEigenvalues: evd.realEigenvalues, imaginaryEigenvalues: evd.imaginaryEigenvalues,
              eigenvectorMatrix: w};
    }

    // ----------------------------------------------------- modal response (analysis.py)
    /**
     * The modes of x' = A x + b u(t) kept for a real output (one of each conjugate pair,
     * weight 2; real ones weight 1): eigenvalues (lr, li), modal participations of b
     * (br, bi) and the complex eigenvectors (vr, vi; column k of 2n rows).
     */
    function modalForm(evd, lu, m, loadVector) {
      const n = m.n, size = 2 * n;
      const re = passiveEigenvalues(evd.realEigenvalues, evd.imaginaryEigenvalues, limits.passive_tolerance);
      const im = evd.imaginaryEigenvalues;
      const w = evd.eigenvectorMatrix;       // real block form: a pair's columns hold Re and Im
      const b = new Array(size).fill(0);
      const minvF = lu.solve(Matrix.columnVector(Array.from(loadVector)));
      for (let i = 0; i < n; i++) b[n + i] = minvF.get(i, 0);
      const wLu = new LuDecomposition(w);
      if (wLu.isSingular()) {
        throw new ModelError("the state matrix of the design has no complete set of eigenvectors (a critically " +
                             "damped or repeated mode): the modal response is not defined");
      }
      const y = wLu.solve(Matrix.columnVector(b));
      const kept = [];
      for (let k = 0; k < size; k++) {
        if (im[k] > 0 && k + 1 < size && im[k + 1] === -im[k]) {
          // columns k, k+1 = Re, Im of the eigenvector of re + i im; x = 2 Re(c v) with
          // 2 c = y_k - i y_{k+1}: participation c, output weight 2 (as the library keeps it)
          const vr = new Float64Array(size), vi = new Float64Array(size);
          for (let i = 0; i < size; i++) { vr[i] = w.get(i, k); vi[i] = w.get(i, k + 1); }
          kept.push({lr: re[k], li: im[k], br: y.get(k, 0) / 2, bi: -y.get(k + 1, 0) / 2, vr, vi, weight: 2, column: k});
          k++;
        } else if (im[k] === 0) {
          const vr = new Float64Array(size);
          for (let i = 0; i < size; i++) vr[i] = w.get(i, k);
          kept.push({lr: re[k], li: 0, br: y.get(k, 0), bi: 0, vr, vi: new Float64Array(size), weight: 1, column: k});
        }
      }
      kept.wLu = wLu;
      return kept;
    }

    /** Output weights w_k = weight * (row @ v_k) over the rows [from, from + n) of v. */
    function outputWeights(kept, row, from) {
      return kept.map((k) => {
        let wr = 0, wi = 0;
        for (let i = 0; i < row.length; i++) { wr += row[i] * k.vr[from + i]; wi += row[i] * k.vi[from + i]; }
        return [k.weight * wr, k.weight * wi];
      });
    }

    /**
     * analysis.modal_superposition for outputs (each a list of weights per kept mode) at
     * the non-decreasing times t: Re(sum_k w_k eta_k(t)), exactly.
     */
    function modalSuperposition(kept, outputs, t) {
      const m = kept.length;
      // powers[k][p] = -beta_k / lambda_k^(p+1)
      const powers = kept.map((k) => {
        const out = [];
        const d = k.lr * k.lr + k.li * k.li;
        const ir = k.lr / d, ii = -k.li / d;            // 1 / lambda
        let pr = -k.br, pi = -k.bi;
        for (let p = 0; p < 4; p++) {
          const nr = pr * ir - pi * ii, ni = pr * ii + pi * ir;
          pr = nr; pi = ni;
          out.push([pr, pi]);
        }
        return out;
      });
      const outPowers = outputs.map((weights) => [0, 1, 2, 3].map((p) => {
        let r = 0;
        for (let k = 0; k < m; k++) r += weights[k][0] * powers[k][p][0] - weights[k][1] * powers[k][p][1];
        return r;                                          // only the real part is used
      }));
      const u0 = segments.initial;
      let etaR = new Float64Array(m), etaI = new Float64Array(m);
      if (u0 !== 0) for (let k = 0; k < m; k++) { etaR[k] = powers[k][0][0] * u0; etaI[k] = powers[k][0][1] * u0; }
      const result = outputs.map(() => new Float64Array(t.length));
      // the modal amplitudes on the last segment (from its start on), for free responses
      let free = null;
      const {breaks, coefficients} = segments;
      const starts = [0].concat(breaks.filter((x) => x > 0));
      let lo = 0;
      for (let s = 0; s < starts.length; s++) {
        const start = starts[s];
        const end = s + 1 < starts.length ? starts[s + 1] : Infinity;
        let index = -1;
        for (let j = 0; j < breaks.length; j++) if (breaks[j] <= start) index = j;
        let cf;
        if (index < 0) cf = [u0, 0, 0, 0];
        else {
          cf = coefficients[index];
          const shift = start - breaks[index];
          if (shift) {
            const [a0, a1, a2, a3] = cf;
            cf = [a0 + shift * (a1 + shift * (a2 + shift * a3)), a1 + shift * (2 * a2 + 3 * a3 * shift),
                  a2 + 3 * a3 * shift, a3];
          }
        }
        const d0 = cubicDerivatives(cf, 0);
        const hr = new Float64Array(m), hi = new Float64Array(m);
        for (let k = 0; k < m; k++) {
          let sr = 0, si = 0;
          for (let p = 0; p < 4; p++) { sr += powers[k][p][0] * d0[p]; si += powers[k][p][1] * d0[p]; }
          hr[k] = etaR[k] - sr; hi[k] = etaI[k] - si;
        }
        while (lo < t.length && t[lo] < start) lo++;
        let hi_ = lo;
        while (hi_ < t.length && t[hi_] < end) hi_++;
        const anyCf = cf.some((c) => c !== 0);
        if (!Number.isFinite(end)) free = {start, hr, hi, zero: !anyCf};
        if (hi_ > lo) {
          // amplitudes folded into the weights
          const amp = outputs.map((weights) => kept.map((_, k) => [
            weights[k][0] * hr[k] - weights[k][1] * hi[k], weights[k][0] * hi[k] + weights[k][1] * hr[k]]));
          // On a uniform grid exp(lambda (j+1) h) = exp(lambda j h) exp(lambda h), restarted
          // from a direct exponential every 128 steps (as analysis._exp_outer does)
          const count = hi_ - lo;
          let uniform = false, step = 0;
          if (count > 256) {
            step = (t[hi_ - 1] - t[lo]) / (count - 1);
            uniform = true;
            for (let j = lo + 1; j < hi_ && uniform; j++) {
              if (Math.abs(t[j] - t[j - 1] - step) > 1e-9 * Math.abs(step) + 1e-12) uniform = false;
            }
          }
          const nq = outputs.length;
          for (let q = 0; q < nq; q++) {
            const row = result[q];
            for (let k = 0; k < m; k++) {
              const lr = kept[k].lr, li = kept[k].li;
              const ar = amp[q][k][0], ai = amp[q][k][1];
              if (ar === 0 && ai === 0) continue;
              const es = Math.exp(lr * step), sr = es * Math.cos(li * step), si = es * Math.sin(li * step);
              let er = 0, ei = 0;
              for (let j = lo; j < hi_; j++) {
                if (!uniform || (j - lo) % 128 === 0) {
                  const tau = uniform ? t[lo] - start + step * (j - lo) : t[j] - start;
                  const e = Math.exp(lr * tau);
                  er = e * Math.cos(li * tau); ei = e * Math.sin(li * tau);
                } else {
                  const nr = er * sr - ei * si;
                  ei = er * si + ei * sr; er = nr;
                }
                row[j] += ar * er - ai * ei;
              }
            }
          }
          if (anyCf) {
            for (let j = lo; j < hi_; j++) {
              const dd = cubicDerivatives(cf, t[j] - start);
              for (let q = 0; q < outputs.length; q++) {
                const op = outPowers[q];
                result[q][j] += op[0] * dd[0] + op[1] * dd[1] + op[2] * dd[2] + op[3] * dd[3];
              }
            }
          }
        }
        if (Number.isFinite(end)) {
          const h = end - start;
          const dh = cubicDerivatives(cf, h);
          for (let k = 0; k < m; k++) {
            let sr = 0, si = 0;
            for (let p = 0; p < 4; p++) { sr += powers[k][p][0] * dh[p]; si += powers[k][p][1] * dh[p]; }
            const e = Math.exp(kept[k].lr * h), er = e * Math.cos(kept[k].li * h), ei = e * Math.sin(kept[k].li * h);
            etaR[k] = sr + er * hr[k] - ei * hi[k];
            etaI[k] = si + er * hi[k] + ei * hr[k];
          }
        }
      }
      result.free = free;
      return result;
    }

    /** Output times 0, dt, ..., n dt as numpy's linspace(0, n dt, n + 1) gives them. */
    const grids = new Map();
    function timeGrid(tEnd, dt) {
      const key = `${tEnd}/${dt}`;
      if (!grids.has(key)) grids.set(key, makeTimeGrid(tEnd, dt));
      return grids.get(key);
    }
    function makeTimeGrid(tEnd, dt) {
      const n = Math.round(tEnd / dt);
      const stop = n * dt, step = stop / n;
      const t = new Float64Array(n + 1);
      for (let k = 0; k <= n; k++) t[k] = k * step;
      t[n] = stop;
      return t;
    }

    // -------------------------------------------------------------- validity check
    function practicalRangeMessage(name, value) {
      const v = variables.get(name);
      if (!v || v.practical_min === null || v.practical_max === null) return null;
      const low = v.practical_min, high = v.practical_max;
      const tolerance = 1e-9 * Math.max(Math.abs(low), Math.abs(high), 1e-300);
      if (low - tolerance <= value && value <= high + tolerance) return null;
      const unit = v.unit === "1" ? "" : ` ${v.unit}`;
      const span = low === high ? `${formatNumber(low)}${unit}` : `${formatNumber(low)}..${formatNumber(high)}${unit}`;
      const side = value > high ? "above" : "below";
      const fixed = low === high ? " (the thesis keeps it at its initial value)" : "";
      return `${name} = ${formatNumber(value)}${unit} is ${side} its practical range ${span}${fixed} ` +
             "(thesis section 4.3, as stored in data/design_variables.csv); the model still evaluates it";
    }

    /**
     * settling.release_modes: the free response after an ideal release from the static
     * equilibrium, as relative amplitudes |c_j| / |x0| and decay rates -Re(lambda_j)
     * (one entry per complex pair and per real eigenvalue).
     */
    function releaseModes(kept, staticQ, outputRow, n) {
      const x = new Array(2 * n).fill(0);
      for (let i = 0; i < n; i++) x[i] = staticQ[i];
      const y = kept.wLu.solve(Matrix.columnVector(x));
      let x0 = 0;
      for (let i = 0; i < n; i++) x0 += outputRow[i] * staticQ[i];
      return kept.map((k) => {
        // 2 c = y_k - i y_{k+1} for a pair (column of its real part at k.column)
        const cr = k.weight === 2 ? y.get(k.column, 0) / 2 : y.get(k.column, 0);
        const ci = k.weight === 2 ? -y.get(k.column + 1, 0) / 2 : 0;
        let or = 0, oi = 0;
        for (let i = 0; i < n; i++) { or += outputRow[i] * k.vr[i]; oi += outputRow[i] * k.vi[i]; }
        const size = k.weight * Math.hypot(or * cr - oi * ci, or * ci + oi * cr);
        return {relative: size / Math.abs(x0), sigma: -k.lr};
      });
    }

    /** settling.envelope_bound_time of settling.significant_modes. */
    function envelopeBoundTime(modes) {
      const band = data.load.band;
      const sorted = modes.slice().sort((p, q) => p.relative - q.relative);
      let cumulative = 0;
      const significant = sorted.filter((mode) => { cumulative += mode.relative; return cumulative > 0.01 * band; });
      const kept = significant.filter((mode) => mode.relative > 0);
      const total = kept.reduce((sum, mode) => sum + mode.relative, 0);
      if (total <= band) return 0;
      if (kept.some((mode) => mode.sigma <= 0)) return Infinity;
      let loose = 0;
      for (const mode of kept) loose = Math.max(loose, Math.max(Math.log(kept.length * mode.relative / band), 0) / mode.sigma);
      for (let i = 0; i <= 400; i++) {
        const t = loose * i / 400;
        let sum = 0;
        for (const mode of kept) sum += Math.exp(-mode.sigma * t) * mode.relative;
        if (sum <= band) return t;
      }
      return loose;
    }

    /**
     * settling.settling_time(result, "measured"): on the grid 0, dt, ... (dt = measure_step_s)
     * from the end of the release on, the time after which the displacement along the force
     * stays within the band of its value at the release (metrics.measured_settling_time);
     * Infinity if it is outside at the last sample.
     *
     * After the release the load is zero, so x(tau) = Re sum_k A_k exp(lambda_k tau) and
     * E(tau) = sum_k |A_k| exp(Re lambda_k tau) >= |x(tau)| decreases: the samples after the
     * first one where E is below the band cannot leave it, so only the samples before it are
     * evaluated, from there backwards, up to the last one outside the band. Same samples,
     * same comparisons as the library's full grid, at a fraction of the cost.
     */
    function measuredSettlingTime(kept, weights, fine) {
      const band = data.load.band;
      let from = 0;
      while (from < fine.length && fine[from] < releaseTime) from++;
      const after = fine.subarray(from);
      const n = after.length;
      const probe = modalSuperposition(kept, [weights], new Float64Array(0));
      const free = probe.free;
      let x = null;
      if (!free || !free.zero || free.start !== releaseTime) {
        // a load that goes on after its last breakpoint: the full response
        [x] = modalSuperposition(kept, [weights], after);
      }
      const m = kept.length;
      const ar = new Float64Array(m), ai = new Float64Array(m), size = new Float64Array(m);
      if (!x) {
        for (let k = 0; k < m; k++) {
          ar[k] = weights[k][0] * free.hr[k] - weights[k][1] * free.hi[k];
          ai[k] = weights[k][0] * free.hi[k] + weights[k][1] * free.hr[k];
          size[k] = Math.hypot(ar[k], ai[k]);
        }
      }
      const value = (j) => {
        if (x) return x[j];
        const tau = after[j] - releaseTime;
        let sum = 0;
        for (let k = 0; k < m; k++) {
          if (size[k] === 0) continue;
          const e = Math.exp(kept[k].lr * tau);
          sum += e * (ar[k] * Math.cos(kept[k].li * tau) - ai[k] * Math.sin(kept[k].li * tau));
        }
        return sum;
      };
      const threshold = band * Math.abs(value(0));
      let top = n;                          // samples from `top` on are inside the band
      if (!x) {
        const envelope = (j) => {
          const tau = after[j] - releaseTime;
          let sum = 0;
          for (let k = 0; k < m; k++) if (size[k] > 0) sum += size[k] * Math.exp(kept[k].lr * tau);
          return sum;
        };
        const safe = threshold * (1 - 1e-9);
        if (envelope(n - 1) <= safe) {
          let lo = 0, hi = n - 1;            // first sample with the envelope inside
          while (lo < hi) {
            const mid = (lo + hi) >> 1;
            if (envelope(mid) <= safe) hi = mid; else lo = mid + 1;
          }
          top = lo;
        }
      }
      for (let j = top - 1; j >= 0; j--) {
        if (Math.abs(value(j)) > threshold) {
          return j === n - 1 ? Infinity : after[j + 1] - releaseTime;
        }
      }
      return 0;
    }

    // --------------------------------------------------------------------- evaluate
    /**
     * One design in one configuration, as microscope_support.evaluate (with a damper:
     * stand_damper.evaluate_with_damper, horizontal directions).
     *
     * @param {Object} values design variables by name (SI), overriding the reading's design
     * @param {number} configuration 1-6 (Table 2.1)
     * @param {Object} [options] reading ("literal" | "updated"), damper ({m2_kg, f2_hz,
     *   zeta2} or null), response (true: the release response on the thesis grid),
     *   modeShapes (true: every mode's displacement at every point), exact (false: skip
     *   the settling time of the exact response)
     * @returns {Object} the fields of Result.summary() under the same names, the settling
     *   time of the exact response, the modes, warnings and (if asked) the response
     */
    function evaluate(values, configuration, options) {
      options = options || {};
      const reading = options.reading || "literal";
      const d = design(values, reading);
      const damper = checkDamper(options.damper);
      const force = [d.Fx, d.Fy, d.Fz];
      const norm = Math.hypot(...force);
      const where = ` in configuration ${configuration}`;
      if (!(norm > 0)) {
        throw new ValidityError([{kind: "zero_force", severity: "error", configuration: null, variables: ["Fx", "Fy", "Fz"],
          message: "the held force (Fx, Fy, Fz) is zero: a release from no load has no response to measure; " +
                   "allowed: a non-zero force [N]"}]);
      }
      const direction = force.map((f) => f / norm);
      const m = assemble(d, configuration, damper);
      const n = m.n;
      // validity.check, in the library's order (dynamics/evaluation.py Result)
      const {condition, smallest} = checkMassMatrix(m.mass, n);
      if (!(smallest > 0)) {
        throw new ValidityError([{kind: "mass_matrix", severity: "error", configuration, variables: [],
          message: `the mass matrix is not positive definite${where} (smallest eigenvalue ${pyG(smallest, 3)}): the ` +
                   "stand has no equation of motion; check the masses, inertias, lengths and centres of mass"}]);
      }
      const findings = [];

      // microscope Jacobian (3 x n), load vector J^T F, static coordinates K^-1 J^T F
      const jm = [0, 1, 2].map((r) => m.jac.subarray((micIndex * 3 + r) * n, (micIndex * 3 + r + 1) * n));
      const loadVector = new Float64Array(n), staticQ = new Float64Array(n), outputRow = new Float64Array(n);
      for (let j = 0; j < n; j++) {
        loadVector[j] = jm[0][j] * force[0] + jm[1][j] * force[1] + jm[2][j] * force[2];
        staticQ[j] = loadVector[j] / m.stiffness[j];
        outputRow[j] = direction[0] * jm[0][j] + direction[1] * jm[1][j] + direction[2] * jm[2][j];
      }
      let staticMm = 0;
      for (let j = 0; j < n; j++) staticMm += outputRow[j] * staticQ[j];
      staticMm *= 1e3;
      // the linear range under the largest force the load applies (validity.static_findings)
      let largest = 0, worst = 0;
      for (let j = 0; j < m.nStand; j++) {
        const rotation = Math.abs(peakLoad * staticQ[j]);
        if (rotation > largest) { largest = rotation; worst = j; }
      }
      const linearLimit = limits.linear_rotation_limit_rad;
      if (largest > linearLimit) {
        const coordinate = data.coordinates[worst], stiffnessName = stiffnessNames[worst];
        const peakForce = force.map((f) => peakLoad * f);
        const maxForce = Math.hypot(...peakForce) * linearLimit / largest;
        const minStiffness = d[stiffnessName] * largest / linearLimit;
        const forces = ["Fx", "Fy", "Fz"].filter((_, i) => peakForce[i] !== 0);
        findings.push({kind: "linear_range", severity: "error", scope: "force", configuration,
          variables: forces.concat([stiffnessName]),
          message: `the static deflection under the held force (${peakForce.map((f) => pyG(f, 4)).join(", ")}) N is ` +
                   `beyond the linear range of the model${where}: joint ${coordinate[0]} rotates ${pyG(largest, 3)} rad ` +
                   `about ${coordinate[1]} (limit ${linearLimit} rad, the small-angle model); allowed for this design: ` +
                   `a force of at most ${pyG(maxForce, 3)} N, or ${stiffnessName} >= ${pyG(minStiffness, 3)} N*m/rad`});
      }
      const linear = !findings.length;

      const {a, lu} = stateMatrix(m);
      const evd = decompose(a);
      const im = evd.imaginaryEigenvalues;
      const re = passiveEigenvalues(evd.realEigenvalues, im, limits.passive_tolerance);
      const modes = modalProperties(re, im);
      const first = modes.findIndex((mode) => mode.zeta < 1);
      if (first < 0) {
        throw new ValidityError([{kind: "no_underdamped_mode", severity: "error", configuration, variables: [],
          message: `every mode is overdamped${where}, so eq. 1.4.1 has no first mode; lower the joint dampings (z..) ` +
                   "or raise the stiffnesses"}]);
      }
      const f1 = modes[first].wn / TWO_PI, zeta1 = modes[first].zeta;
      const settling = zeta1 > 1e-12 ? settlingTimeEq141(modes[first].wn, zeta1) : Infinity;
      const tEnd = data.load.t_end_s, dt = data.load.t_step_s;
      const windowS = tEnd - releaseTime;
      if (zeta1 === 0 || !Number.isFinite(settling)) {
        findings.push({kind: "undamped", severity: "warning", configuration, variables: [],
          message: `the first mode is undamped${where} (damping ratio 0): the stand never settles, so the settling ` +
                   "time is inf and S covers only its window"});
      } else if (settling > windowS) {
        findings.push({kind: "not_settled_in_window", severity: "warning", configuration, variables: [],
          message: `the 2 % settling time ${pyG(settling, 4)} s (eq. 1.4.1) is longer than the ${pyG(windowS, 4)} s ` +
                   `after the release that S of eq. 2.1.2 sums${where}: the response has not settled inside S's window, ` +
                   "so S measures only that part"});
      }

      // S (objective.release_objective_s_mm): the velocity along the force at the last N
      // output times of the thesis grid; not defined beyond the linear range
      const kept = modalForm(evd, lu, m, loadVector);
      const grid = timeGrid(tEnd, dt);
      const nWindow = Math.round(0.75 * tEnd / dt);
      const window = grid.subarray(grid.length - nWindow);
      const velocityWeights = outputWeights(kept, outputRow, n);
      const displacementWeights = outputWeights(kept, outputRow, 0);
      let objective = null;
      if (linear) {
        const [velocity] = modalSuperposition(kept, [velocityWeights], window);
        let sum = 0;
        for (let j = 0; j < nWindow; j++) sum += Math.abs(velocity[j]) * tEnd;
        objective = sum / nWindow * 1e3;
      }

      // settling time of the exact response (settling.settling_time "measured", relative
      // to the release amplitude, so defined beyond the linear range too), followed past
      // t_end up to a bound of the envelope time when it has not settled by then
      let measured = null;
      if (options.exact !== false) {
        const step = data.load.measure_step_s;
        measured = measuredSettlingTime(kept, displacementWeights, timeGrid(tEnd, step));
        if (measured === Infinity) {
          const bound = envelopeBoundTime(releaseModes(kept, staticQ, outputRow, n));
          if (Number.isFinite(bound)) {
            const endS = releaseTime + bound + step;
            const fineStep = Math.max(step, endS / (MAX_MEASURED_SAMPLES - 1));
            const count = Math.ceil((endS + fineStep) / fineStep);
            const times = new Float64Array(count);
            for (let i = 0; i < count; i++) times[i] = i * fineStep;
            measured = measuredSettlingTime(kept, displacementWeights, times);
          }
        }
      }

      const warnings = [];
      for (const [name, value] of Object.entries(d)) {
        const message = practicalRangeMessage(name, value);
        if (message) warnings.push({kind: "practical_range", severity: "warning", configuration: null, variables: [name], message});
      }
      warnings.push(...findings);

      const result = {
        first_frequency_hz: f1,
        damping_ratio: zeta1,
        static_deflection_mm: linear ? staticMm : null,
        settling_time_s: settling,
        objective_s_mm: objective,
        settling_time_measured_s: measured,
        configuration,
        reading,
        frequencies_hz: modes.map((mode) => mode.wn / TWO_PI),
        damping_ratios: modes.map((mode) => mode.zeta),
        modes: adamsModes(modes),
        first_mode: first,
        mass_condition: condition,
        within_linear_range: linear,
        findings,
        warnings,
      };
      if (damper) Object.assign(result, {m2_kg: damper.m2_kg, f2_hz: damper.f2_hz, zeta2: damper.zeta2});
      if (options.response && linear) {
        const [x, v] = modalSuperposition(kept, [displacementWeights, velocityWeights], grid);
        result.response = {time_s: Array.from(grid), displacement_mm: Array.from(x, (value) => value * 1e3),
                           velocity_mm_s: Array.from(v, (value) => value * 1e3)};
      }
      if (options.modeShapes) {
        result.mode_shapes = modeShapes(evd, re, m);
        for (const shape of result.mode_shapes.modes) {
          const match = result.modes.find((mode) => mode.imag_hz > 0 &&
            Math.abs(mode.imag_hz - shape.damped_frequency_hz) <= 1e-9 * shape.damped_frequency_hz);
          shape.mode = match ? match.mode : null;
        }
      }
      return result;
    }

    /** analysis.adams_mode_table: modes sorted by damped frequency (stable). */
    function adamsModes(modes) {
      const order = modes.map((_, i) => i).sort((i, j) => (modes[i].wd - modes[j].wd) || (i - j));
      return order.map((i, k) => ({
        mode: k + 1,
        undamped_natural_frequency_hz: modes[i].wn / TWO_PI,
        damping_ratio: modes[i].zeta,
        real_hz: modes[i].re / TWO_PI,
        imag_hz: modes[i].wd / TWO_PI,
      }));
    }

    /**
     * Result.mode_shapes / mode_displacements: the underdamped modes by ascending |lambda|,
     * coordinates normalised to a unit largest entry, displacement of every point [m per
     * unit largest rotation] (complex: re, im), and the points' equilibrium positions [m].
     */
    function modeShapes(evd, re, m) {
      const n = m.n, size = 2 * n;
      const im = evd.imaginaryEigenvalues;
      const w = evd.eigenvectorMatrix;
      const shapes = [];
      for (let k = 0; k + 1 < size; k++) {
        if (!(im[k] > 0 && im[k + 1] === -im[k])) continue;
        const vr = new Float64Array(n), vi = new Float64Array(n);
        let big = 0, bigIndex = 0;
        for (let i = 0; i < n; i++) {
          vr[i] = w.get(i, k); vi[i] = w.get(i, k + 1);
          const size_ = Math.hypot(vr[i], vi[i]);
          if (size_ > big) { big = size_; bigIndex = i; }
        }
        const dr = vr[bigIndex], di = vi[bigIndex], dd = dr * dr + di * di;
        for (let i = 0; i < n; i++) {
          const r = (vr[i] * dr + vi[i] * di) / dd, s = (vi[i] * dr - vr[i] * di) / dd;
          vr[i] = r; vi[i] = s;
        }
        const points = [];
        for (let p = 0; p < nPoints; p++) {
          const u = [];
          for (let r = 0; r < 3; r++) {
            let ur = 0, ui = 0;
            const row = m.jac.subarray((p * 3 + r) * n, (p * 3 + r + 1) * n);
            for (let i = 0; i < n; i++) { ur += row[i] * vr[i]; ui += row[i] * vi[i]; }
            u.push([ur, ui]);
          }
          points.push(u);
        }
        const size_ = Math.hypot(re[k], im[k]);
        shapes.push({frequency_hz: size_ / TWO_PI, damping_ratio: -re[k] / size_, damped_frequency_hz: im[k] / TWO_PI,
                     coordinates_re: Array.from(vr),
                     coordinates_im: Array.from(vi), points});
        k++;
      }
      // numbered as Adams numbers the modes (adamsModes: by damped frequency)
      shapes.sort((a, b) => a.damped_frequency_hz - b.damped_frequency_hz);
      const positions = fns.point_positions(m.params);    // 3 x nPoints, row-major
      const pointPositions = data.points.map((_, p) => [0, 1, 2].map((r) => positions[r * nPoints + p]));
      return {modes: shapes, point_positions_m: pointPositions, points: data.points};
    }

    return {
      evaluate,
      design,
      checkValue,
      practicalRangeMessage,
      assemble,
      loadSegments: () => segments,
      DesignError,
      ValidityError,
      ModelError,
      pyG,
      data,
      version: data.version,
    };
  }

  createMicroscopeExplorer.DesignError = DesignError;
  createMicroscopeExplorer.ModelError = ModelError;
  createMicroscopeExplorer.ValidityError = ValidityError;
  createMicroscopeExplorer.pyG = pyG;
  createMicroscopeExplorer.loadSegments = loadSegments;
  createMicroscopeExplorer.settlingTimeEq141 = settlingTimeEq141;
  createMicroscopeExplorer.formatNumber = formatNumber;
  return createMicroscopeExplorer;
});
