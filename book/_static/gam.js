// The compendium's page behaviour: one button opens or closes every code cell of the page,
// and each rotatable wrench space is drawn by plotly.js (served from _static beside this
// file), which is loaded once, and only on pages that show one: it is 4.8 MB, and a script
// tag per figure made the browser parse it once per figure.
var gamStatic = document.currentScript.src.replace(/[^/]*$/, "");

function gamDrawWrenchSpaces(divs) {
  divs.forEach(function (div) {
    if (!window.Plotly) { div.textContent = "plotly.js did not load"; return; }
    var spec = JSON.parse(document.getElementById(div.dataset.spec).textContent);
    Plotly.newPlot(div, spec.data, spec.layout, {responsive: true, displaylogo: false})
      .then(function () { div.setAttribute("data-rendered", "1"); });
  });
}

document.addEventListener("DOMContentLoaded", function () {
  document.querySelectorAll("button.toggle-code").forEach(function (b) {
    b.addEventListener("click", function () {
      var open = b.getAttribute("aria-pressed") !== "true";
      document.querySelectorAll("details.hide").forEach(function (d) { d.open = open; });
      b.setAttribute("aria-pressed", String(open));
      b.textContent = open ? "hide all code" : "show all code";
    });
  });
  var divs = document.querySelectorAll("div.gws-3d");
  if (!divs.length) return;
  if (window.Plotly) { gamDrawWrenchSpaces(divs); return; }
  var s = document.createElement("script");
  s.src = gamStatic + "plotly.min.js";
  s.onload = s.onerror = function () { gamDrawWrenchSpaces(divs); };
  document.head.appendChild(s);
});
