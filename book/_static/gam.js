// The compendium's page behaviour: one button opens or closes every code cell of the page,
// and each rotatable wrench space is drawn by plotly.js (served from _static).
document.addEventListener("DOMContentLoaded", function () {
  document.querySelectorAll("button.toggle-code").forEach(function (b) {
    b.addEventListener("click", function () {
      var open = b.getAttribute("aria-pressed") !== "true";
      document.querySelectorAll("details.hide").forEach(function (d) { d.open = open; });
      b.setAttribute("aria-pressed", String(open));
      b.textContent = open ? "hide all code" : "show all code";
    });
  });
  document.querySelectorAll("div.gws-3d").forEach(function (div) {
    if (!window.Plotly) { div.textContent = "plotly.js did not load"; return; }
    var spec = JSON.parse(document.getElementById(div.dataset.spec).textContent);
    Plotly.newPlot(div, spec.data, spec.layout, {responsive: true, displaylogo: false})
      .then(function () { div.setAttribute("data-rendered", "1"); });
  });
});
