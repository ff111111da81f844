// The page "Explore a design" (book/explorer.md): inputs, results of the six configurations,
// the release response, the modes and a mode shape in 3-D, warnings, the PARAMS download
// and the address that encodes the design. All physics is in engine.js (the library's
// computation); this file only reads inputs and draws.
(function () {
  "use strict";

  const started = performance.now();
  const engine = createMicroscopeExplorer(mlMatrix, MICROSCOPE_GENERATED_MODEL, MICROSCOPE_EXPLORER_DATA);
  window.microscopeExplorer = engine;
  const root = document.getElementById("microscope-explorer");
  if (!root) return;
  const data = engine.data;
  const CONFIGURATIONS = Object.keys(data.configurations).map(Number);
  // axis 1-3 are set by the configuration (Table 2.1), so they are not inputs here
  const SET_BY_CONFIGURATION = new Set(["axis1", "axis2", "axis3"]);
  const GROUP_TITLES = {
    stiffness: "Joint stiffness", damping: "Joint damping", mass: "Masses", length: "Link lengths",
    force: "Held force at the microscope", inertia: "Inertias", angle: "Axis angles (axis 4-6)",
    centre_of_mass: "Centres of mass (fraction of the link length)", geometry: "Geometry",
    model_reading: "Model reading parameters",
  };
  const COLOURS = {current: "#0b6e8a", thesis: "#888888"};

  const state = {reading: "literal", values: {}, damper: null, configuration: 4, mode: 0};
  const fields = new Map();          // name -> {input, slider, hint, variable}
  let last = null;                   // last successful evaluation of the six configurations
  const baselines = {};              // reading -> thesis design's results

  // ------------------------------------------------------------------ small helpers
  function el(tag, attributes, children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attributes || {})) {
      if (k === "text") e.textContent = v;
      else if (k === "class") e.className = v;
      else e.setAttribute(k, v);
    }
    for (const child of children || []) e.appendChild(typeof child === "string" ? document.createTextNode(child) : child);
    return e;
  }
  const fmt = (value, digits) => {
    if (value === null || value === undefined) return "not defined";
    if (value === Infinity) return "does not settle";
    if (!Number.isFinite(value)) return "not defined";
    return Number(value.toPrecision(digits || 4)).toString();
  };
  const change = (value, reference) => (Number.isFinite(value) && Number.isFinite(reference) && reference !== 0
    ? `${value >= reference ? "+" : ""}${((value - reference) / reference * 100).toFixed(1)} %` : "");
  const unitText = (unit) => (unit === "1" ? "" : unit);
  const mean = (items) => (items.every(Number.isFinite) ? items.reduce((a, b) => a + b, 0) / items.length : NaN);

  // ------------------------------------------------------------------------- the address
  function readHash() {
    const text = decodeURIComponent(location.hash.replace(/^#/, ""));
    if (!text) return;
    for (const part of text.split("&")) {
      const [key, value] = part.split("=");
      if (key === "reading" && data.readings[value]) state.reading = value;
      else if (key === "configuration" && CONFIGURATIONS.includes(Number(value))) state.configuration = Number(value);
      else if (key === "damper") {
        const [m2, f2, zeta2] = value.split(",").map(Number);
        if ([m2, f2, zeta2].every(Number.isFinite)) state.damper = {m2_kg: m2, f2_hz: f2, zeta2};
      } else if (fields.has(key) && Number.isFinite(Number(value))) state.values[key] = Number(value);
    }
  }
  function writeHash() {
    const parts = [];
    if (state.reading !== "literal") parts.push(`reading=${state.reading}`);
    for (const [name, value] of Object.entries(state.values)) parts.push(`${name}=${value}`);
    if (state.damper) parts.push(`damper=${state.damper.m2_kg},${state.damper.f2_hz},${state.damper.zeta2}`);
    if (state.configuration !== 4) parts.push(`configuration=${state.configuration}`);
    history.replaceState(null, "", parts.length ? `#${parts.join("&")}` : location.pathname + location.search);
  }

  // ------------------------------------------------------------------------ the inputs
  const controls = el("div", {class: "mx-controls"});
  const readingSelect = el("select", {id: "mx-reading", "aria-label": "model reading"},
    Object.keys(data.readings).map((r) => el("option", {value: r, text: r === "literal" ? "literal (the text as written)" : "updated (fitted to the thesis's Adams results)"})));
  const damperBox = el("input", {type: "checkbox", id: "mx-damper"});
  const damperFields = {};
  const damperRow = el("div", {class: "mx-damper"});
  for (const [key, label, unit, low] of [["m2_kg", "m2", "kg", "m2 > 0 kg"], ["f2_hz", "f2", "Hz", "f2 > 0 Hz"], ["zeta2", "zeta2", "", "zeta2 >= 0"]]) {
    const input = el("input", {type: "number", step: "any", id: `mx-${key}`, value: String(data.damper.table_5_3[key])});
    const hint = el("span", {class: "mx-hint", text: `allowed: ${low}`});
    damperFields[key] = {input, hint};
    damperRow.appendChild(el("label", {class: "mx-field"}, [el("span", {class: "mx-name", text: `${label}${unit ? ` [${unit}]` : ""}`}), input, hint]));
  }
  controls.appendChild(el("div", {class: "mx-top"}, [
    el("label", {}, ["Reading: ", readingSelect]),
    el("label", {}, [damperBox, " tuned mass damper at the Yoke's centre of mass (two horizontal directions, chapter 5)"]),
  ]));
  controls.appendChild(damperRow);

  // the most influential variables by the book's Sobol indices (chapter 4) first, then
  // the groups of Table 2.2
  const influential = [];
  for (const names of Object.values(data.influential || {})) {
    for (const name of names) if (!influential.includes(name) && !SET_BY_CONFIGURATION.has(name)) influential.push(name);
  }
  const groupOf = (v) => (influential.includes(v.name) ? "influential" : v.group);
  GROUP_TITLES.influential = "Most influential (the book's Sobol indices, chapter 4: settling time and S)";
  const groups = (influential.length ? ["influential"] : []).concat(
    data.groups.filter((g) => data.variables.some((v) => groupOf(v) === g && !SET_BY_CONFIGURATION.has(v.name))));
  const groupBox = el("div", {class: "mx-groups"});
  if (!influential.length) {
    groupBox.appendChild(el("p", {class: "mx-hint", text: "Grouped as Table 2.2 (the book's Sobol ranking is shown first in a built book)."}));
  }
  for (const group of groups) {
    const open = influential.length ? group === "influential" || group === "stiffness" : ["stiffness", "centre_of_mass", "mass"].includes(group);
    const box = el("details", open ? {open: ""} : {});
    box.appendChild(el("summary", {text: GROUP_TITLES[group] || group}));
    const members = group === "influential" ? influential.map((n) => data.variables.find((v) => v.name === n))
      : data.variables.filter((x) => groupOf(x) === group && !SET_BY_CONFIGURATION.has(x.name));
    for (const v of members) {
      const input = el("input", {type: "number", step: "any", id: `mx-${v.name}`, "aria-label": v.name});
      const hasStudy = v.study_min !== null && v.study_max !== null;
      const slider = hasStudy ? el("input", {type: "range", min: String(v.study_min), max: String(v.study_max),
                                              step: String((v.study_max - v.study_min) / 200), "aria-label": `${v.name} slider`}) : null;
      const ranges = [`allowed: ${v.allowed.text}`];
      if (v.practical_min !== null) ranges.push(`practical: ${v.practical_min === v.practical_max ? fmt(v.practical_min, 6) : `${fmt(v.practical_min, 6)} to ${fmt(v.practical_max, 6)}`}`);
      if (hasStudy) ranges.push(`study: ${fmt(v.study_min, 6)} to ${fmt(v.study_max, 6)}`);
      const hint = el("span", {class: "mx-hint", text: ranges.join("; ")});
      const label = el("label", {class: "mx-field", title: v.description},
        [el("span", {class: "mx-name", text: `${v.name}${unitText(v.unit) ? ` [${v.unit}]` : ""}`}), input].concat(slider ? [slider] : []).concat([hint]));
      box.appendChild(label);
      fields.set(v.name, {input, slider, hint, variable: v, ranges: ranges.join("; ")});
      input.addEventListener("input", () => onValue(v.name, input.value, false));
      if (slider) slider.addEventListener("input", () => onValue(v.name, slider.value, true));
    }
    groupBox.appendChild(box);
  }
  controls.appendChild(groupBox);
  const buttons = el("div", {class: "mx-buttons"});
  const download = el("button", {type: "button", id: "mx-download", text: "Download PARAMS YAML"});
  const reset = el("button", {type: "button", id: "mx-reset", text: "Back to the thesis design"});
  const linkNote = el("span", {class: "mx-hint", text: "The page's address encodes this design: copy it to share it."});
  buttons.append(download, reset, linkNote);
  controls.appendChild(buttons);

  // ----------------------------------------------------------------------- the outputs
  const status = el("div", {class: "mx-status", id: "mx-status", role: "status"});
  const results = el("div", {class: "mx-results", id: "mx-results"});
  const warningsBox = el("ul", {class: "mx-warnings", id: "mx-warnings"});
  const plotConfig = el("select", {id: "mx-plot-configuration", "aria-label": "configuration of the plot"},
    CONFIGURATIONS.map((c) => el("option", {value: String(c), text: `configuration ${c}`})));
  const plot = el("canvas", {id: "mx-plot", width: "760", height: "300", "aria-label": "release response"});
  const modesList = el("div", {class: "mx-modes", id: "mx-modes"});
  const modeSelect = el("select", {id: "mx-mode", "aria-label": "mode shown in 3-D"});
  const view = el("canvas", {id: "mx-view", width: "420", height: "380", "aria-label": "mode shape in 3-D"});
  const outputs = el("div", {class: "mx-outputs"}, [
    status,
    el("h3", {text: "The six configurations (Table 2.1)"}), results,
    el("h3", {text: "Warnings"}), warningsBox,
    el("h3", {}, ["Release response in ", plotConfig]), plot,
    el("p", {class: "mx-hint", text: "Displacement of the microscope along the held force under eq. 2.1.1 (the exact modal response; grey: the thesis design)."}),
    el("h3", {text: "Modes (as Adams lists them) and a mode shape"}),
    el("div", {class: "mx-modes-row"}, [modesList, el("div", {}, [el("label", {}, ["Mode shown: ", modeSelect]), view,
      el("p", {class: "mx-hint", text: "Drag to rotate. Base, Support, Arm, Yoke and the microscope; dots: centres of mass."})])]),
  ]);
  root.append(el("div", {class: "mx-layout"}, [controls, outputs]));

  // ----------------------------------------------------------------- value handling
  function reading() { return data.readings[state.reading]; }
  function showValues() {
    readingSelect.value = state.reading;
    for (const [name, f] of fields) {
      const value = name in state.values ? state.values[name] : reading()[name];
      f.input.value = String(value);
      if (f.slider) f.slider.value = String(value);
      f.input.classList.remove("mx-invalid");
      f.hint.textContent = f.ranges;
      f.hint.classList.remove("mx-error");
      if (name in state.values) {
        // a value from the address is checked as a typed one
        try { engine.checkValue(name, value); } catch (error) {
          f.input.classList.add("mx-invalid");
          f.hint.textContent = `refused: ${error.message}`;
          f.hint.classList.add("mx-error");
        }
      }
    }
    damperBox.checked = !!state.damper;
    damperRow.hidden = !state.damper;
    if (state.damper) for (const key of Object.keys(damperFields)) damperFields[key].input.value = String(state.damper[key]);
    plotConfig.value = String(state.configuration);
  }

  function onValue(name, text, fromSlider) {
    const f = fields.get(name);
    const value = text.trim() === "" ? NaN : Number(text);
    try {
      engine.checkValue(name, value);
    } catch (error) {
      f.input.classList.add("mx-invalid");
      f.hint.textContent = `refused: ${error.message}`;
      f.hint.classList.add("mx-error");
      schedule();
      return;
    }
    f.input.classList.remove("mx-invalid");
    f.hint.textContent = f.ranges;
    f.hint.classList.remove("mx-error");
    if (fromSlider) f.input.value = String(value);
    else if (f.slider) f.slider.value = String(value);
    if (value === reading()[name]) delete state.values[name];
    else state.values[name] = value;
    schedule();
  }

  function readDamper() {
    if (!damperBox.checked) { state.damper = null; return null; }
    const out = {};
    let bad = null;
    for (const [key, f] of Object.entries(damperFields)) {
      const value = Number(f.input.value);
      const ok = f.input.value.trim() !== "" && Number.isFinite(value) && (key === "zeta2" ? value >= 0 : value > 0);
      f.input.classList.toggle("mx-invalid", !ok);
      f.hint.classList.toggle("mx-error", !ok);
      if (!ok) bad = key;
      out[key] = value;
    }
    if (bad) return bad;
    state.damper = out;
    return null;
  }

  let pending = false;
  function schedule() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; recompute(); });
  }

  // ------------------------------------------------------------------------ compute
  function evaluateAll(values, readingName, damper, plotC) {
    return CONFIGURATIONS.map((c) => engine.evaluate(values, c, {reading: readingName, damper,
      response: c === plotC, modeShapes: c === plotC}));
  }

  function baseline() {
    const key = `${state.reading}/${state.configuration}`;
    if (!baselines[key]) baselines[key] = evaluateAll({}, state.reading, null, state.configuration);
    return baselines[key];
  }

  function recompute() {
    const invalid = Array.from(fields.values()).filter((f) => f.input.classList.contains("mx-invalid"));
    const damperProblem = readDamper();
    if (invalid.length || damperProblem) {
      const names = invalid.map((f) => f.variable.name).concat(damperProblem ? [damperProblem] : []);
      setStatus(`Not recomputed: ${names.join(", ")} ${names.length > 1 ? "are" : "is"} outside the allowed range (see the field). ` +
                (last ? "The results below are of the last valid design." : "Nothing is shown until it is corrected."), true);
      return;
    }
    writeHash();
    let current;
    const t0 = performance.now();
    try {
      const key = `${state.reading}/${state.configuration}`;
      const isThesis = !Object.keys(state.values).length && !state.damper;
      current = isThesis && baselines[key] ? baselines[key]
        : evaluateAll(state.values, state.reading, state.damper, state.configuration);
      if (isThesis) baselines[key] = current;     // the thesis design is its own reference
    } catch (error) {
      const f = error.variable && fields.get(error.variable);
      if (f) { f.input.classList.add("mx-invalid"); f.hint.textContent = `refused: ${error.message}`; f.hint.classList.add("mx-error"); }
      setStatus(`The model cannot analyse this design: ${error.message}. ` +
                (last ? "The results below are of the last valid design." : "Nothing is shown until it is corrected."), true);
      return;
    }
    const seconds = (performance.now() - t0) / 1000;
    last = current;
    setStatus(`Computed in the browser in ${(seconds * 1000).toFixed(0)} ms (six configurations with their responses).`, false);
    drawResults(current, baseline());
    drawWarnings(current);
    drawModes(current[CONFIGURATIONS.indexOf(state.configuration)]);
    drawPlot(current[CONFIGURATIONS.indexOf(state.configuration)], baseline()[CONFIGURATIONS.indexOf(state.configuration)]);
  }

  function setStatus(text, problem) {
    status.textContent = text;
    status.classList.toggle("mx-error", problem);
    root.classList.toggle("mx-stale", problem && last !== null);
  }

  // ------------------------------------------------------------------------- drawing
  const COLUMNS = [
    ["first_frequency_hz", "f1 [Hz]"], ["damping_ratio", "zeta1"], ["static_deflection_mm", "static deflection [mm]"],
    ["settling_time_measured_s", "settling time, exact response [s]"], ["settling_time_s", "settling time, eq. 1.4.1 [s]"],
    ["objective_s_mm", "S [mm]"],
  ];
  function drawResults(current, thesis) {
    results.replaceChildren();
    results.style.gridTemplateColumns = `auto repeat(${COLUMNS.length}, 1fr)`;
    const cell = (text, cls) => results.appendChild(el("div", {class: cls || "mx-cell", text}));
    cell("configuration", "mx-head");
    for (const [, title] of COLUMNS) cell(title, "mx-head");
    current.forEach((r, i) => {
      cell(String(CONFIGURATIONS[i]), "mx-cell mx-rowhead");
      for (const [key] of COLUMNS) {
        const c = results.appendChild(el("div", {class: "mx-cell"}, [fmt(r[key])]));
        const d = change(r[key], thesis[i][key]);
        if (d && d !== "+0.0 %") c.appendChild(el("span", {class: "mx-change", text: ` (${d})`}));
      }
    });
    cell("mean", "mx-cell mx-rowhead mx-mean");
    for (const [key] of COLUMNS) cell(fmt(mean(current.map((r) => r[key]))), "mx-cell mx-mean");
    cell("thesis design, mean", "mx-cell mx-rowhead");
    for (const [key] of COLUMNS) cell(fmt(mean(thesis.map((r) => r[key]))), "mx-cell");
    cell("change of the mean", "mx-cell mx-rowhead");
    for (const [key] of COLUMNS) cell(change(mean(current.map((r) => r[key])), mean(thesis.map((r) => r[key]))) || "not defined", "mx-cell");
  }

  function drawWarnings(current) {
    warningsBox.replaceChildren();
    const seen = new Map();
    current.forEach((r, i) => {
      for (const w of r.warnings) {
        if (!seen.has(w.message)) seen.set(w.message, []);
        seen.get(w.message).push(CONFIGURATIONS[i]);
      }
    });
    for (const [message, configurations] of seen) {
      // the library's messages name their configuration already; the practical ranges do not
      const where = configurations.length === CONFIGURATIONS.length || / in configuration \d/.test(message)
        ? "" : ` (configuration ${configurations.join(", ")})`;
      warningsBox.appendChild(el("li", {text: message + where}));
    }
    if (!seen.size) warningsBox.appendChild(el("li", {class: "mx-ok", text: "None: the design is inside the practical ranges and the model's validity."}));
  }

  function niceTicks(low, high, count) {
    const span = high - low || 1;
    const raw = span / count, power = 10 ** Math.floor(Math.log10(raw));
    const step = [1, 2, 5, 10].map((m) => m * power).find((s) => s >= raw);
    const ticks = [];
    for (let v = Math.ceil(low / step) * step; v <= high + 1e-9 * span; v += step) ticks.push(Number(v.toPrecision(12)));
    return ticks;
  }

  function drawPlot(current, thesis) {
    const ctx = plot.getContext("2d");
    const w = plot.width, h = plot.height, left = 60, right = 10, top = 14, bottom = 36;
    ctx.clearRect(0, 0, w, h);
    const series = [[thesis.response, COLOURS.thesis, "thesis design"]];
    if (current.response) series.push([current.response, COLOURS.current, "this design"]);
    else {
      ctx.fillStyle = "#c0392b"; ctx.font = "13px sans-serif";
      ctx.fillText("This design's response is not defined: beyond the model's linear range (see the warnings).", left, h - 50);
    }
    let ymin = Infinity, ymax = -Infinity;
    for (const [r] of series) for (const y of r.displacement_mm) { ymin = Math.min(ymin, y); ymax = Math.max(ymax, y); }
    const pad = 0.05 * (ymax - ymin || 1);
    ymin -= pad; ymax += pad;
    const tmax = thesis.response.time_s[thesis.response.time_s.length - 1];
    const X = (t) => left + (w - left - right) * t / tmax;
    const Y = (y) => top + (h - top - bottom) * (ymax - y) / (ymax - ymin);
    ctx.font = "12px sans-serif";
    ctx.strokeStyle = "#ddd"; ctx.fillStyle = "#333"; ctx.lineWidth = 1;
    for (const t of niceTicks(0, tmax, 10)) {
      ctx.beginPath(); ctx.moveTo(X(t), top); ctx.lineTo(X(t), h - bottom); ctx.stroke();
      ctx.fillText(String(t), X(t) - 6, h - bottom + 14);
    }
    for (const y of niceTicks(ymin, ymax, 6)) {
      ctx.beginPath(); ctx.moveTo(left, Y(y)); ctx.lineTo(w - right, Y(y)); ctx.stroke();
      ctx.fillText(String(y), 4, Y(y) + 4);
    }
    ctx.fillText("time [s]", w / 2, h - 6);
    ctx.save(); ctx.translate(12, h / 2 + 60); ctx.rotate(-Math.PI / 2); ctx.restore();
    ctx.fillText("[mm]", 4, top + 2);
    series.forEach(([r, colour, name], k) => {
      ctx.strokeStyle = colour; ctx.lineWidth = k ? 1.6 : 1.2;
      ctx.setLineDash(k ? [] : [5, 3]);
      ctx.beginPath();
      r.time_s.forEach((t, i) => (i ? ctx.lineTo(X(t), Y(r.displacement_mm[i])) : ctx.moveTo(X(t), Y(r.displacement_mm[i]))));
      ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = colour; ctx.fillText(name, w - right - 110, top + 14 + 14 * k);
    });
  }

  function drawModes(r) {
    modesList.replaceChildren();
    modesList.appendChild(el("div", {class: "mx-head", text: "mode"}));
    modesList.appendChild(el("div", {class: "mx-head", text: "frequency [Hz]"}));
    modesList.appendChild(el("div", {class: "mx-head", text: "damping ratio"}));
    for (const m of r.modes) {
      modesList.appendChild(el("div", {class: "mx-cell", text: String(m.mode)}));
      modesList.appendChild(el("div", {class: "mx-cell", text: fmt(m.undamped_natural_frequency_hz, 5)}));
      modesList.appendChild(el("div", {class: "mx-cell", text: fmt(m.damping_ratio, 4)}));
    }
    const shapes = r.mode_shapes.modes;
    const chosen = Math.min(state.mode, shapes.length - 1);
    modeSelect.replaceChildren(...shapes.map((s, i) => el("option", {value: String(i),
      text: `mode ${s.mode}: ${fmt(s.frequency_hz, 4)} Hz, zeta ${fmt(s.damping_ratio, 3)}`})));
    modeSelect.value = String(chosen);
    animation.shapes = r.mode_shapes;
    animation.mode = chosen;
  }

  // --------------------------------------------------------- the mode shape in 3-D
  const animation = {shapes: null, mode: 0, yaw: -0.6, pitch: 0.35, dragging: null};
  const CHAIN = ["O", "A", "B", "C", "D", "Microscope"];
  const COMS = ["CoM Base", "CoM Support", "CoM Arm", "CoM Yoke", "Microscope"];
  function drawView(time) {
    const ctx = view.getContext("2d");
    const w = view.width, h = view.height;
    ctx.clearRect(0, 0, w, h);
    const s = animation.shapes;
    if (s && s.modes.length) {
      const mode = s.modes[animation.mode];
      const index = (name) => s.points.indexOf(name);
      let size = 0, biggest = 0;
      for (const p of s.point_positions_m) size = Math.max(size, Math.hypot(...p));
      for (const u of mode.points) biggest = Math.max(biggest, Math.hypot(...u.map(([a, b]) => Math.hypot(a, b))));
      const amplitude = biggest > 0 ? 0.12 * size / biggest : 0;
      const phase = 2 * Math.PI * time / 1500;
      const c = Math.cos(phase), sn = Math.sin(phase);
      const cy = Math.cos(animation.yaw), sy = Math.sin(animation.yaw), cp = Math.cos(animation.pitch), sp = Math.sin(animation.pitch);
      const scale = 0.9 * Math.min(w, h) / (2 * size || 1);
      const centre = [0, 1, 2].map((r) => s.point_positions_m.reduce((a, p) => a + p[r], 0) / s.point_positions_m.length);
      const project = (p) => {
        // world y up, about the stand's centre; yaw about y, then pitch about the screen's horizontal
        const q = [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
        const x1 = cy * q[0] + sy * q[2], z1 = -sy * q[0] + cy * q[2];
        const y2 = cp * q[1] - sp * z1;
        return [w / 2 + scale * x1, h / 2 - scale * y2];
      };
      const position = (name, moving) => {
        const i = index(name), p = s.point_positions_m[i];
        if (!moving) return p;
        return p.map((v, r) => v + amplitude * (mode.points[i][r][0] * c - mode.points[i][r][1] * sn));
      };
      // floor grid and axes for orientation
      ctx.strokeStyle = "#e3e3e3"; ctx.lineWidth = 1;
      for (let g = -1; g <= 1; g += 0.5) {
        const half = 0.6 * size;
        let a = project([g * half, 0, -half]), b = project([g * half, 0, half]);
        ctx.beginPath(); ctx.moveTo(...a); ctx.lineTo(...b); ctx.stroke();
        a = project([-half, 0, g * half]); b = project([half, 0, g * half]);
        ctx.beginPath(); ctx.moveTo(...a); ctx.lineTo(...b); ctx.stroke();
      }
      for (const [moving, colour, width] of [[false, "#bbbbbb", 2], [true, COLOURS.current, 4]]) {
        ctx.strokeStyle = colour; ctx.lineWidth = width;
        ctx.beginPath();
        CHAIN.forEach((name, k) => { const q = project(position(name, moving)); if (k) ctx.lineTo(...q); else ctx.moveTo(...q); });
        ctx.stroke();
        ctx.fillStyle = colour;
        for (const name of COMS) {
          const q = project(position(name, moving));
          ctx.beginPath(); ctx.arc(q[0], q[1], name === "Microscope" ? 7 : 4, 0, 2 * Math.PI); ctx.fill();
        }
      }
      ctx.fillStyle = "#333"; ctx.font = "12px sans-serif";
      ctx.fillText(`mode ${mode.mode}: ${fmt(mode.frequency_hz, 4)} Hz (animated slowly)`, 8, 16);
    }
    requestAnimationFrame(drawView);
  }
  view.addEventListener("pointerdown", (e) => { animation.dragging = [e.clientX, e.clientY]; view.setPointerCapture(e.pointerId); });
  view.addEventListener("pointermove", (e) => {
    if (!animation.dragging) return;
    animation.yaw += (e.clientX - animation.dragging[0]) * 0.01;
    animation.pitch = Math.max(-1.5, Math.min(1.5, animation.pitch + (e.clientY - animation.dragging[1]) * 0.01));
    animation.dragging = [e.clientX, e.clientY];
  });
  view.addEventListener("pointerup", () => { animation.dragging = null; });

  // ------------------------------------------------------------------ PARAMS download
  function paramsYaml() {
    const lines = ["# A design from the book's page \"Explore a design\".",
                   "# Build the book with it:   make book PARAMS=this-file.yaml",
                   "# Check it without building: microscope-support check-params this-file.yaml"];
    const names = Object.keys(state.values);
    if (names.length) {
      lines.push("design:");
      for (const name of names) {
        const v = fields.get(name).variable;
        const key = /^[A-Za-z_][A-Za-z0-9_]*$/.test(name) ? name : `"${name}"`;
        lines.push(`  ${key}: ${state.values[name]}${unitText(v.unit) ? `  # ${v.unit}` : ""}`);
      }
    } else {
      lines.push("design: {}  # the thesis design (Table 2.2)");
    }
    if (state.reading !== "literal") lines.push("all:  # every chapter that declares the parameter", `  reading: ${state.reading}`);
    if (state.damper) {
      lines.push(`# The explorer's damper (m2 = ${state.damper.m2_kg} kg, f2 = ${state.damper.f2_hz} Hz, ` +
                 `zeta2 = ${state.damper.zeta2}) is not a build parameter: chapter 5 designs its own dampers.`);
    }
    return lines.join("\n") + "\n";
  }
  download.addEventListener("click", () => {
    const blob = new Blob([paramsYaml()], {type: "text/yaml"});
    const a = el("a", {href: URL.createObjectURL(blob), download: "explorer-design.yaml"});
    document.body.appendChild(a); a.click(); a.remove();
  });
  reset.addEventListener("click", () => { state.values = {}; state.damper = null; showValues(); schedule(); });
  readingSelect.addEventListener("change", () => { state.reading = readingSelect.value; state.values = {}; showValues(); schedule(); });
  damperBox.addEventListener("change", () => {
    damperRow.hidden = !damperBox.checked;
    if (damperBox.checked && !state.damper) {
      for (const key of Object.keys(damperFields)) damperFields[key].input.value = String(data.damper.table_5_3[key]);
    }
    schedule();
  });
  for (const f of Object.values(damperFields)) f.input.addEventListener("input", schedule);
  plotConfig.addEventListener("change", () => { state.configuration = Number(plotConfig.value); schedule(); });
  modeSelect.addEventListener("change", () => { state.mode = Number(modeSelect.value); animation.mode = state.mode; });

  readHash();
  showValues();
  recompute();
  requestAnimationFrame(drawView);
  // readyMs: from this script's start; interactiveAt: from the navigation's start (the
  // results of the six configurations drawn, the inputs live)
  engine.page = {paramsYaml, state, recompute, readyMs: performance.now() - started, interactiveAt: performance.now()};
})();
