// Shared by every armplan report: draw the figures listed in ARMPLAN.figures (id -> figure).
"use strict";
window.armplanReady = false;
const ARMPLAN_CONFIG = {responsive: true, displaylogo: false, scrollZoom: true};
function armplanDraw(figs) {
  return Promise.all(Object.entries(figs || {}).map(([id, fig]) =>
    Plotly.newPlot(id, fig.data, fig.layout, ARMPLAN_CONFIG)));
}
