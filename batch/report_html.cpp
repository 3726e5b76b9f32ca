#include "batch/report_html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

namespace rfeps::batch {

using nlohmann::json;

namespace {

std::string escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

// Inline markup of one line: `code` and **bold** spans, the rest escaped.
std::string inline_md(const std::string& s) {
  std::string o;
  bool code = false, bold = false;
  std::string run;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '`') {
      o += code ? "<code>" + escape(run) + "</code>" : escape(run);
      run.clear();
      code = !code;
    } else if (!code && c == '*' && i + 1 < s.size() && s[i + 1] == '*') {
      o += escape(run) + (bold ? "</b>" : "<b>");
      run.clear();
      bold = !bold;
      ++i;
    } else {
      run += c;
    }
  }
  o += code ? "`" + escape(run) : escape(run);
  if (bold) o += "</b>";
  return o;
}

std::vector<std::string> split_row(const std::string& line) {
  std::vector<std::string> cells;
  std::string t = line;
  if (!t.empty() && t.front() == '|') t.erase(0, 1);
  if (!t.empty() && t.back() == '|') t.pop_back();
  std::string cell;
  bool code = false;
  for (char c : t) {
    if (c == '`') code = !code;
    if (c == '|' && !code) {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell += c;
    }
  }
  cells.push_back(cell);
  for (std::string& c : cells) {
    const auto b = c.find_first_not_of(' '), e = c.find_last_not_of(' ');
    c = b == std::string::npos ? std::string() : c.substr(b, e - b + 1);
  }
  return cells;
}

std::string fmt(double v, int prec) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

std::string noise_text(double n) {
  char b[32];
  std::snprintf(b, sizeof b, "%g%%", n * 100.0);
  return b;
}

struct MetricSpec {
  const char* key;
  const char* label;
  double scale;
};
constexpr MetricSpec kMetrics[] = {{"cd", "CD x1e4", 1e4}, {"f1", "F1", 1},       {"nc", "NC", 1},
                                   {"ecd", "ECD x1e2", 1e2}, {"ef1", "EF1", 1}};

const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                          "#17becf", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"};

// One line chart: x the noise levels (evenly spaced), y the metric; series name -> noise -> value.
std::string svg_plot(const MetricSpec& m, const std::vector<double>& noises,
                     const std::map<std::string, std::map<double, double>>& series) {
  const int W = 360, H = 240, L = 52, R = 12, T = 26, B = 40;
  double lo = 1e300, hi = -1e300;
  for (const auto& [name, s] : series)
    for (const auto& [n, v] : s) {
      lo = std::min(lo, v * m.scale);
      hi = std::max(hi, v * m.scale);
    }
  if (!(hi >= lo)) lo = 0, hi = 1;
  if (hi - lo < 1e-12) hi = lo + 1;
  const double pad = 0.06 * (hi - lo);
  lo -= pad;
  hi += pad;
  auto X = [&](std::size_t i) {
    return L + (noises.size() < 2 ? (W - L - R) / 2.0 : (W - L - R) * static_cast<double>(i) / (noises.size() - 1));
  };
  auto Y = [&](double v) { return T + (H - T - B) * (1 - (v - lo) / (hi - lo)); };
  std::ostringstream o;
  o << "<svg class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" viewBox=\"0 0 " << W << ' ' << H << "\" data-metric=\"" << m.key << "\">";
  o << "<text x=\"" << W / 2 << "\" y=\"16\" text-anchor=\"middle\" font-size=\"13\">" << m.label
    << " vs noise</text>";
  o << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << W - L - R << "\" height=\"" << H - T - B
    << "\" fill=\"none\" stroke=\"#999\"/>";
  for (int k = 0; k <= 4; ++k) {
    const double v = lo + (hi - lo) * k / 4.0;
    o << "<text x=\"" << L - 4 << "\" y=\"" << fmt(Y(v) + 4, 1) << "\" text-anchor=\"end\" font-size=\"10\">"
      << fmt(v, 3) << "</text>";
  }
  for (std::size_t i = 0; i < noises.size(); ++i)
    o << "<text x=\"" << fmt(X(i), 1) << "\" y=\"" << H - B + 14 << "\" text-anchor=\"middle\" font-size=\"10\">"
      << noise_text(noises[i]) << "</text>";
  std::size_t k = 0;
  for (const auto& [name, s] : series) {
    const char* colour = kPalette[k % (sizeof kPalette / sizeof *kPalette)];
    std::ostringstream pts;
    for (std::size_t i = 0; i < noises.size(); ++i) {
      const auto it = s.find(noises[i]);
      if (it == s.end()) continue;
      pts << fmt(X(i), 1) << ',' << fmt(Y(it->second * m.scale), 1) << ' ';
      o << "<circle cx=\"" << fmt(X(i), 1) << "\" cy=\"" << fmt(Y(it->second * m.scale), 1) << "\" r=\"2.5\" fill=\""
        << colour << "\"><title>" << escape(name) << ' ' << noise_text(noises[i]) << ": "
        << fmt(it->second * m.scale, 4) << "</title></circle>";
    }
    o << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1.5\" points=\"" << pts.str() << "\"/>";
    o << "<text x=\"" << L + 6 << "\" y=\"" << H - 6 - 12 * static_cast<int>(series.size() - 1 - k)
      << "\" font-size=\"10\" fill=\"" << colour << "\">" << escape(name) << "</text>";
    ++k;
  }
  o << "</svg>";
  return o.str();
}

// "rfeps+rpd", with the parameter set when it is not the default.
std::string method_name(const json& p) {
  std::string m = "?";
  if (p.contains("method") && p["method"].is_object())
    m = p["method"].value("consolidation", std::string("?")) + "+" + p["method"].value("reconstruction", std::string("?"));
  const std::string set = p.value("parameter_set", std::string("default"));
  if (set != "default") m += " " + set;
  const std::string rob = p.value("robustness", std::string());
  if (!rob.empty() && rob != "none") m += " " + rob;
  return m;
}

std::string model_name(const json& p) {
  return p.contains("model") && p["model"].is_object() ? p["model"].value("name", std::string("?")) : std::string("?");
}

}  // namespace

std::string markdown_to_html(const std::string& md) {
  std::istringstream in(md);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  std::ostringstream o;
  for (std::size_t i = 0; i < lines.size();) {
    const std::string& l = lines[i];
    if (l.empty()) {
      ++i;
      continue;
    }
    if (l[0] == '#') {
      std::size_t level = 0;
      while (level < l.size() && l[level] == '#') ++level;
      level = std::min<std::size_t>(level + 1, 6);  // the page's own h1 is the title
      const std::string text = l.substr(l.find_first_not_of("# "));
      o << "<h" << level << '>' << inline_md(text) << "</h" << level << ">\n";
      ++i;
      continue;
    }
    if (l[0] == '|') {
      std::vector<std::vector<std::string>> rows;
      std::vector<std::string> align;
      for (; i < lines.size() && !lines[i].empty() && lines[i][0] == '|'; ++i) {
        const std::vector<std::string> cells = split_row(lines[i]);
        const bool sep = std::all_of(cells.begin(), cells.end(), [](const std::string& c) {
          return !c.empty() && c.find_first_not_of("-:") == std::string::npos;
        });
        if (sep) {
          for (const std::string& c : cells) align.push_back(c.back() == ':' ? "right" : "left");
          continue;
        }
        rows.push_back(cells);
      }
      o << "<table class=\"summary\">\n";
      for (std::size_t r = 0; r < rows.size(); ++r) {
        o << "<tr>";
        for (std::size_t c = 0; c < rows[r].size(); ++c) {
          const char* tag = r == 0 ? "th" : "td";
          o << '<' << tag;
          if (c < align.size() && align[c] == "right") o << " class=\"num\"";
          o << '>' << inline_md(rows[r][c]) << "</" << tag << '>';
        }
        o << "</tr>\n";
      }
      o << "</table>\n";
      continue;
    }
    std::string para;
    for (; i < lines.size() && !lines[i].empty() && lines[i][0] != '#' && lines[i][0] != '|'; ++i)
      para += (para.empty() ? "" : " ") + lines[i];
    o << "<p>" << inline_md(para) << "</p>\n";
  }
  return o.str();
}

std::string report_html(const std::string& summary_markdown, const std::vector<HtmlCase>& cases) {
  // Per (method, parameter set): noise -> mean over models of each metric (ok cases only).
  std::set<double> noise_set;
  std::map<std::string, std::map<std::string, std::map<double, std::pair<double, int>>>> acc;  // metric -> series
  for (const HtmlCase& hc : cases) {
    const json& r = hc.record;
    if (r.value("status", "") != "ok" || !r.contains("metrics") || !r.contains("parameters")) continue;
    const json& p = r["parameters"];
    const double noise = p.value("noise", 0.0);
    noise_set.insert(noise);
    const std::string series = method_name(p);
    for (const MetricSpec& m : kMetrics)
      if (r["metrics"].contains(m.key) && r["metrics"][m.key].is_number()) {
        auto& cell = acc[m.key][series][noise];
        cell.first += r["metrics"][m.key].get<double>();
        cell.second += 1;
      }
  }
  const std::vector<double> noises(noise_set.begin(), noise_set.end());
  std::ostringstream plots;
  for (const MetricSpec& m : kMetrics) {
    std::map<std::string, std::map<double, double>> series;
    for (const auto& [name, s] : acc[m.key])
      for (const auto& [n, sum] : s) series[name][n] = sum.first / sum.second;
    if (!series.empty()) plots << svg_plot(m, noises, series) << '\n';
  }

  std::set<std::string> models, methods;
  std::ostringstream cards;
  int n_cards = 0;
  for (const HtmlCase& hc : cases) {
    const json& r = hc.record;
    const json p = r.value("parameters", json::object());
    const std::string id = r.value("id", std::string("?"));
    const std::string model = model_name(p);
    const std::string method = method_name(p);
    const double noise = p.value("noise", 0.0);
    models.insert(model);
    methods.insert(method);
    const bool ok = r.value("status", "") == "ok";
    const json m = r.value("metrics", json::object());
    auto metric = [&](const char* k) { return m.contains(k) && m[k].is_number() ? m[k].get<double>() : std::nan(""); };
    const double f1 = metric("f1"), cd = metric("cd"), ef1 = metric("ef1");
    ++n_cards;
    cards << "<div class=\"card" << (ok ? "" : " failed") << "\" data-model=\"" << escape(model) << "\" data-noise=\""
          << noise << "\" data-method=\"" << escape(method) << "\" data-f1=\"" << (std::isnan(f1) ? -1 : f1)
          << "\" data-cd=\"" << (std::isnan(cd) ? 1e9 : cd) << "\" data-ef1=\"" << (std::isnan(ef1) ? -1 : ef1)
          << "\" data-id=\"" << escape(id) << "\">";
    const std::string href = hc.folder.empty() ? std::string() : escape(hc.folder) + "/";
    if (!href.empty()) cards << "<a href=\"" << href << "\">";
    if (hc.has_preview)
      cards << "<img src=\"" << href << "preview.png\" alt=\"preview of " << escape(id) << "\">";
    else
      cards << "<div class=\"nopreview\">no preview</div>";
    if (!href.empty()) cards << "</a>";
    cards << "<div class=\"caption\"><b>" << escape(model) << "</b> " << noise_text(noise) << " " << escape(method);
    if (ok)
      cards << "<br>F1 " << fmt(f1, 3) << " &middot; EF1 " << fmt(ef1, 3) << " &middot; CD x1e4 " << fmt(cd * 1e4, 3);
    else
      cards << "<br>failed: " << escape(r.value("error", std::string("?")));
    cards << " &middot; <a href=\"" << href << "case.json\">case.json</a></div></div>\n";
  }
  auto options = [](const std::set<std::string>& values) {
    std::string o = "<option value=\"\">all</option>";
    for (const std::string& v : values) o += "<option value=\"" + escape(v) + "\">" + escape(v) + "</option>";
    return o;
  };
  std::string noise_opts = "<option value=\"\">all</option>";
  for (double n : noises) {
    std::ostringstream v;
    v << n;
    noise_opts += "<option value=\"" + v.str() + "\">" + noise_text(n) + "</option>";
  }

  std::ostringstream o;
  o << R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>rfeps report</title>
<style>
body{font-family:sans-serif;margin:1.5em;color:#222;max-width:1400px}
table.summary{border-collapse:collapse;margin:.5em 0 1.2em;font-size:13px}
table.summary td,table.summary th{border:1px solid #ccc;padding:2px 6px}
table.summary th{background:#f0f0f0}td.num{text-align:right}
code{background:#f4f4f4;padding:0 2px}
.plots{display:flex;flex-wrap:wrap;gap:8px}
.controls{margin:.6em 0;display:flex;gap:1em;flex-wrap:wrap;font-size:14px}
#gallery{display:flex;flex-wrap:wrap;gap:10px}
.card{width:300px;border:1px solid #ccc;padding:4px;font-size:12px;background:#fff}
.card.failed{border-color:#d62728;background:#fff4f4}
.card img{width:300px;height:auto;display:block}
.nopreview{width:300px;height:225px;display:flex;align-items:center;justify-content:center;background:#eee;color:#777}
.hidden{display:none}
</style></head>
<body>
<h1>rfeps report</h1>
<nav><a href="#tables">tables</a> &middot; <a href="#plots">plots</a> &middot; <a href="#gallery-section">gallery</a></nav>
<section id="tables">
)" << markdown_to_html(summary_markdown)
    << R"(</section>
<section id="plots"><h2>Metrics against the noise level (mean over models)</h2><div class="plots">
)" << plots.str()
    << R"(</div></section>
<section id="gallery-section"><h2>Gallery</h2>
<div class="controls">
<label>model <select id="f-model">)" << options(models) << R"(</select></label>
<label>noise <select id="f-noise">)" << noise_opts << R"(</select></label>
<label>method <select id="f-method">)" << options(methods) << R"(</select></label>
<label>sort <select id="f-sort"><option value="id">case</option><option value="f1">F1 (worst first)</option><option value="ef1">EF1 (worst first)</option><option value="cd">CD (worst first)</option></select></label>
<span id="f-count"></span>
</div>
<div id="gallery" data-cases=")" << n_cards << R"(">
)" << cards.str()
    << R"(</div></section>
<pre id="rfeps-selftest"></pre>
<script>
(function(){
  var g=document.getElementById('gallery');
  var cards=Array.prototype.slice.call(g.querySelectorAll('.card'));
  var sel=function(id){return document.getElementById(id);};
  function apply(){
    var m=sel('f-model').value,n=sel('f-noise').value,k=sel('f-method').value,s=sel('f-sort').value,shown=0;
    cards.forEach(function(c){
      var ok=(!m||c.dataset.model===m)&&(!n||String(parseFloat(c.dataset.noise))===String(parseFloat(n)))&&(!k||c.dataset.method===k);
      c.classList.toggle('hidden',!ok); if(ok) shown++;
    });
    var sorted=cards.slice();
    if(s==='f1'||s==='ef1') sorted.sort(function(a,b){return parseFloat(a.dataset[s])-parseFloat(b.dataset[s]);});
    else if(s==='cd') sorted.sort(function(a,b){return parseFloat(b.dataset.cd)-parseFloat(a.dataset.cd);});
    sorted.forEach(function(c){g.appendChild(c);});
    sel('f-count').textContent=shown+' of '+cards.length+' cases';
    return shown;
  }
  ['f-model','f-noise','f-method','f-sort'].forEach(function(id){sel(id).addEventListener('change',apply);});
  apply();
  if(location.hash!=='#selftest') return;
  function visible(){return cards.filter(function(c){return !c.classList.contains('hidden');}).length;}
  function report(){
    var imgs=Array.prototype.slice.call(document.images);
    var r={images:imgs.length,loaded:imgs.filter(function(i){return i.complete&&i.naturalWidth>0;}).length,
           tables:document.querySelectorAll('table.summary').length,plots:document.querySelectorAll('svg.plot').length,
           cards:cards.length,filters:[],table_rows:{}};
    Array.prototype.slice.call(document.querySelectorAll('table.summary')).forEach(function(t){
      var h=t.previousElementSibling; while(h&&!/^H[1-6]$/.test(h.tagName)) h=h.previousElementSibling;
      var key=h?h.textContent:'';
      if(!(key in r.table_rows)) r.table_rows[key]=t.rows.length-1;});
    var ms=sel('f-model'); 
    for(var i=1;i<ms.options.length;i++){ms.value=ms.options[i].value;ms.dispatchEvent(new Event('change'));
      r.filters.push({model:ms.value,shown:visible(),expected:cards.filter(function(c){return c.dataset.model===ms.value;}).length});}
    ms.value='';ms.dispatchEvent(new Event('change'));r.all_shown=visible();
    sel('rfeps-selftest').textContent='RFEPS-SELFTEST '+JSON.stringify(r);
  }
  if(document.readyState==='complete') report(); else window.addEventListener('load',report);
})();
</script>
</body></html>
)";
  return o.str();
}

}  // namespace rfeps::batch
