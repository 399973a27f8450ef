// Campaign report: every plot is drawn from the runs that pass the world/planner filter.
"use strict";
(function () {
  const D = ARMPLAN;
  const COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];
  const color = (p) => COLORS[D.planners.indexOf(p) % COLORS.length];
  const checked = (cls) => Array.from(document.querySelectorAll("input." + cls)).filter(e => e.checked).map(e => e.value);
  // one small plot per world (independent y axes), one box per planner
  function facets(worlds, yTitle, log) {
    const n = Math.max(worlds.length, 1), gap = 0.06, w = (1 - gap * (n - 1)) / n, layout = {
      height: 380, margin: {l: 60, r: 10, t: 30, b: 80}, showlegend: false, annotations: []};
    worlds.forEach((wd, i) => {
      const s = i === 0 ? "" : String(i + 1), x0 = i * (w + gap);
      layout["xaxis" + s] = {domain: [x0, x0 + w], anchor: "y" + s, type: "category", tickangle: -30};
      layout["yaxis" + s] = {anchor: "x" + s, type: log ? "log" : "linear", title: i === 0 ? {text: yTitle} : undefined};
      layout.annotations.push({text: wd, x: x0 + w / 2, y: 1.0, xref: "paper", yref: "paper", yanchor: "bottom", showarrow: false});
    });
    return layout;
  }
  function boxes(runs, worlds, planners, key, onlyOk) {
    const data = [];
    worlds.forEach((wd, i) => planners.forEach(p => {
      const y = runs.filter(r => r.world === wd && r.planner === p && (!onlyOk || r.success) && r[key] !== null).map(r => r[key]);
      if (!y.length) return;
      const s = i === 0 ? "" : String(i + 1);
      data.push({type: "box", y: y, x: y.map(() => p), name: p, xaxis: "x" + s, yaxis: "y" + s, boxpoints: "all",
                 jitter: 0.4, pointpos: 0, marker: {color: color(p), size: 4}, line: {color: color(p)}});
    }));
    return data;
  }
  function successFig(worlds, planners) {
    const data = planners.map(p => {
      const rows = D.summary.filter(s => s.planner === p && worlds.includes(s.world));
      return {type: "bar", name: p, x: rows.map(s => s.world), y: rows.map(s => 100 * s.success_rate),
              marker: {color: color(p)}, error_y: {type: "data", symmetric: false,
              array: rows.map(s => 100 * (s.success_ci_high - s.success_rate)),
              arrayminus: rows.map(s => 100 * (s.success_rate - s.success_ci_low))},
              hovertemplate: "%{x}: %{y:.0f} %<extra>" + p + "</extra>"};
    });
    return {data: data, layout: {barmode: "group", height: 340, margin: {l: 60, r: 10, t: 10, b: 60},
            yaxis: {title: {text: "success rate (%)"}, range: [0, 105]}}};
  }
  function draw() {
    const worlds = D.worlds.filter(w => checked("f-world").includes(w));
    const planners = D.planners.filter(p => checked("f-planner").includes(p));
    const runs = D.runs.filter(r => worlds.includes(r.world) && planners.includes(r.planner));
    document.querySelectorAll("tr[data-world]").forEach(tr => {
      const ok = worlds.includes(tr.dataset.world) && planners.includes(tr.dataset.planner) &&
        (!tr.dataset.planner2 || planners.includes(tr.dataset.planner2));
      tr.style.display = ok ? "" : "none";
    });
    const withDur = worlds.filter(w => runs.some(r => r.world === w && r.duration !== null));
    const withGap = worlds.filter(w => runs.some(r => r.world === w && r.gap !== null));
    const figs = {
      success: successFig(worlds, planners),
      length: {data: boxes(runs, worlds, planners, "length", true), layout: facets(worlds, "length", false)},
      gap: {data: boxes(runs, withGap, planners, "gap", true), layout: facets(withGap, "gap (%)", false)},
      time: {data: boxes(runs, worlds, planners, "time", false), layout: facets(worlds, "wall time (s)", true)},
      duration: {data: boxes(runs, withDur, planners, "duration", true), layout: facets(withDur, "duration (s)", false)},
    };
    const notes = {gap: withGap.length ? null : "No optimum known for the selected worlds.",
                   duration: withDur.length ? null : "No trajectory durations in this store (point worlds, or a bench that stores none)."};
    return Promise.all(Object.entries(figs).map(([id, f]) => {
      const el = document.getElementById(id);
      if (notes[id]) { Plotly.purge(el); el.innerHTML = `<p class="note">${notes[id]}</p>`; return Promise.resolve(); }
      if (!el.classList.contains("js-plotly-plot")) el.innerHTML = "";
      return Plotly.react(el, f.data, f.layout, ARMPLAN_CONFIG);
    }));
  }
  document.querySelectorAll(".filters input").forEach(e => e.addEventListener("change", () => {
    window.armplanReady = false; draw().then(() => { window.armplanReady = true; });
  }));
  draw().then(() => { window.armplanReady = true; });
})();
