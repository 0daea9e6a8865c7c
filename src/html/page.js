// The per-image table of the affmetrics report: sort by a column (click or
// Enter/Space on its button; again to reverse), filter rows by image key.
// The address can ask for both on load: #sort=jaccard, #sort=-jaccard
// (descending), #filter=knife, joined by &.
(function () {
  "use strict";
  var table = document.getElementById("per-image");
  if (!table) { return; }
  var body = table.tBodies[0];
  var heads = Array.prototype.slice.call(table.tHead.rows[0].cells);
  var filter = document.getElementById("filter");
  var count = document.getElementById("shown");

  // Plain code-unit order (as the keys are sorted in the files), not the locale's.
  function order(x, y) { return x < y ? -1 : (x > y ? 1 : 0); }

  function cellValue(row, i) {
    var cell = row.cells[i];
    var v = cell.getAttribute("data-v");
    if (v === null) { return cell.textContent; }
    return v === "" ? null : parseFloat(v);
  }

  function sortBy(name, descending) {
    var i = heads.findIndex(function (th) { return th.getAttribute("data-col") === name; });
    if (i < 0) { return false; }
    var rows = Array.prototype.slice.call(body.rows);
    rows.sort(function (a, b) {
      var x = cellValue(a, i), y = cellValue(b, i);
      // Undefined values (n/a) go last in either direction.
      if (x === null || y === null) { return (x === null) - (y === null); }
      var c = typeof x === "number" ? x - y : order(String(x), String(y));
      // Ties by image key, ascending in either direction.
      return c !== 0 ? (descending ? -c : c)
        : order(a.cells[0].textContent, b.cells[0].textContent);
    });
    rows.forEach(function (r) { body.appendChild(r); });
    heads.forEach(function (th, j) {
      th.setAttribute("aria-sort", j === i ? (descending ? "descending" : "ascending") : "none");
    });
    table.setAttribute("data-sorted", (descending ? "-" : "") + name);
    return true;
  }

  function applyFilter(text) {
    var needle = text.toLowerCase(), shown = 0;
    Array.prototype.forEach.call(body.rows, function (r) {
      var hit = r.cells[0].textContent.toLowerCase().indexOf(needle) >= 0;
      r.hidden = !hit;
      shown += hit ? 1 : 0;
    });
    if (count) { count.textContent = String(shown); }
  }

  heads.forEach(function (th) {
    var button = th.querySelector("button");
    if (!button) { return; }
    button.addEventListener("click", function () {
      var name = th.getAttribute("data-col");
      sortBy(name, th.getAttribute("aria-sort") === "ascending");
    });
  });
  if (filter) {
    filter.addEventListener("input", function () { applyFilter(filter.value); });
  }

  location.hash.replace(/^#/, "").split("&").forEach(function (part) {
    var kv = part.split("=");
    var value = decodeURIComponent(kv[1] || "");
    if (kv[0] === "sort" && value) {
      var desc = value.charAt(0) === "-";
      sortBy(desc ? value.slice(1) : value, desc);
    } else if (kv[0] === "filter" && filter) {
      filter.value = value;
      applyFilter(value);
    }
  });
})();
