// The report as one HTML page (report.html): the same model and the same words as the
// Markdown table (report_render.cpp), with links to each run's files and its figures. It
// opens from file:// with nothing fetched: styles and script are inlined
// (report_html_page.cpp), every link is a relative path, every text escaped.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "colearn/error.hpp"
#include "host/report/report_html_page.hpp"
#include "host/report/report_parts.hpp"
#include "host/run/files/run_folder.hpp"

namespace colearn::host::report {

namespace fs = std::filesystem;

namespace {

/// Figures a run folder's page shows at most: a folder of 10,000 images is not a figure set.
constexpr std::size_t kMaxFiguresPerRun = 40;

/// Text as HTML: element content and quoted attribute values alike.
std::string escaped(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

/// A relative path as a URL path: '/' and '=' kept, every byte but the unreserved ones
/// percent-encoded (a '#' or '?' in a folder name is part of the name, not of the URL).
std::string url_path(const fs::path& relative) {
  std::string out;
  for (unsigned char c : relative.generic_string()) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.' || c == '~' || c == '=') out += static_cast<char>(c);
    else out += fmt::format("%{:02X}", c);
  }
  return out.empty() ? "." : out;
}

/// `path` relative to the folder the page is in.
std::string href(const std::string& path, const fs::path& base) {
  return escaped(url_path(fs::absolute(path).lexically_normal().lexically_relative(base)));
}

std::string number_text(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string(); }

/// A cell the script sorts by number: data-v holds the full value ("" = none, sorted last).
std::string number_cell(double v) {
  return std::isfinite(v) ? fmt::format("<td class=num data-v=\"{}\">{}</td>", v, number_text(v)) : "<td class=num data-v=\"\"></td>";
}

std::string header_cells(const std::vector<std::pair<std::string, bool>>& columns) {
  std::string out = "<thead><tr>";
  for (const auto& [name, numeric] : columns)
    out += fmt::format("<th data-type={} title=\"click to sort\">{}</th>", numeric ? "num" : "text", escaped(name));
  return out + "</tr></thead>";
}

/// The PNG and SVG files of a run (or of a sweep): its folder's, its plots/'s and its
/// figures/'s (the study's, figures:), by name. A figure drawn in
/// both is shown once (the PNG; the SVG linked).
struct Figure {
  std::string image, vector;  // paths; vector "" when there is no SVG beside the image
};

std::vector<Figure> folder_figures(const fs::path& where) {
  std::vector<fs::path> files;
  for (const fs::path& folder : {where, where / "plots", where / "figures"}) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) continue;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string ext = it->path().extension().string();
      const std::string name = it->path().filename().string();
      if ((ext == ".png" || ext == ".svg") && name.find(".tmp-") == std::string::npos && it->is_regular_file(ec))
        files.push_back(it->path());
    }
  }
  std::sort(files.begin(), files.end());
  std::vector<Figure> figures;
  for (const fs::path& f : files) {
    fs::path png = f, svg = f;
    png.replace_extension(".png");
    svg.replace_extension(".svg");
    const bool has_png = std::binary_search(files.begin(), files.end(), png);
    if (f.extension() == ".svg" && has_png) continue;  // shown with its PNG
    const bool has_svg = f.extension() == ".png" && std::binary_search(files.begin(), files.end(), svg);
    figures.push_back({f.string(), has_svg ? svg.string() : ""});
    if (figures.size() == kMaxFiguresPerRun) break;
  }
  return figures;
}

std::string run_links(const ReportRun& run, const fs::path& base) {
  std::string out = fmt::format("<a href=\"{}/\">{}</a>", href(run.path, base), escaped(run.short_name));
  if (run.status == "pending") return out;
  for (const char* file : {"config.yaml", "run.log"})
    if (std::error_code ec; fs::exists(fs::path(run.path) / file, ec))
      out += fmt::format(" <a class=file href=\"{}\">{}</a>", href((fs::path(run.path) / file).string(), base), file);
  return out;
}

std::string runs_table(const Report& report, const fs::path& base) {
  std::vector<std::pair<std::string, bool>> columns{{"run", false}, {"status", false}, {"at", false},
                                                    {"certificate", false}, {"warnings", true}};
  for (const std::string& k : report.keys) columns.emplace_back(k, false);
  for (const std::string& m : report.metrics) columns.emplace_back(m, true);
  std::string out = "<table id=runs>" + header_cells(columns) + "<tbody>\n";
  for (const ReportRow& row : report.rows) {
    const ReportRun& run = report.runs[row.run];
    const bool violated = run.certificate_state == CertificateState::Violated;
    out += fmt::format("<tr{} title=\"{}\"><td>{}</td><td>{}</td><td>{}</td><td{}>{}</td>{}", violated ? " class=violated" : "",
                       escaped(run.name), run_links(run, base), escaped(run.status), escaped(detail::at_cell(row, run)),
                       violated ? " class=flag" : "", escaped(detail::certificate_cell(run)),
                       number_cell(static_cast<double>(run.warning_count)));
    for (const std::string& k : report.keys) {
      const auto it = run.config.find(k);
      out += "<td>" + (it == run.config.end() ? std::string() : escaped(it->second)) + "</td>";
    }
    for (double v : row.values) out += number_cell(v);
    out += "</tr>\n";
  }
  return out + "</tbody></table>\n";
}

std::string groups_table(const Report& report) {
  std::vector<std::pair<std::string, bool>> columns;
  for (const std::string& k : report.group_by) columns.emplace_back(k, false);
  columns.insert(columns.end(), {{"runs", true}, {"status", false}, {"certificate", false}, {"warnings", true}});
  for (const std::string& m : report.metrics) {
    columns.emplace_back(m + " mean", true);
    columns.emplace_back(m + " std", true);
    columns.emplace_back(m + " n", true);
  }
  std::string out = fmt::format("<h2>{} group(s) of {} run(s)</h2>\n<p>mean, sample std and n over the completed runs of "
                                "each group.</p>\n<table id=groups>{}<tbody>\n",
                                report.groups.size(), report.runs.size(), header_cells(columns));
  for (const ReportGroup& g : report.groups) {
    out += g.certificates_violated ? "<tr class=violated>" : "<tr>";
    for (const std::string& v : g.values) out += "<td>" + escaped(v) + "</td>";
    out += number_cell(static_cast<double>(g.runs));
    out += fmt::format("<td>{}</td><td{}>{}</td>", escaped(detail::group_status_cell(g)),
                       g.certificates_violated ? " class=flag" : "", escaped(detail::group_certificate_cell(g)));
    out += number_cell(static_cast<double>(g.warnings));
    for (const GroupStat& s : g.stats) out += number_cell(s.mean) + number_cell(s.std) + number_cell(static_cast<double>(s.n));
    out += "</tr>\n";
  }
  return out + "</tbody></table>\n";
}

std::string figure_list(const std::vector<Figure>& figures, const fs::path& base) {
  std::string out;
  for (const Figure& f : figures) {
    const std::string name = fs::path(f.image).filename().string();
    out += fmt::format("<figure><a href=\"{0}\"><img loading=lazy src=\"{0}\" alt=\"{1}\"></a><figcaption>{1}{2}</figcaption></figure>\n",
                       href(f.image, base), escaped(name),
                       f.vector.empty() ? std::string() : fmt::format(" (<a href=\"{}\">SVG</a>)", href(f.vector, base)));
  }
  return out;
}

/// The folder's own figures when it is not a run itself (a sweep's `figures:`, a reference
/// table's from report --figures), then each run's, folded (a sweep of 240 runs is a long
/// page) and loaded when unfolded.
std::string figures_section(const Report& report, const fs::path& base) {
  std::string out;
  std::error_code ec;
  const auto normal = [](const fs::path& p) {
    fs::path n = fs::absolute(p).lexically_normal();
    return n.filename().empty() ? n.parent_path() : n;  // "DIR/" is DIR
  };
  const bool base_is_run = std::any_of(report.runs.begin(), report.runs.end(),
                                       [&](const ReportRun& run) { return normal(run.path) == normal(base); });
  if (!base_is_run)
    if (const std::vector<Figure> own = folder_figures(base); !own.empty())
      out += fmt::format("<details class=figures open><summary>this {} ({} figure(s))</summary>\n{}</details>\n",
                         fs::exists(base / "manifest.json", ec) ? "sweep" : "folder", own.size(), figure_list(own, base));
  std::size_t runs_with_figures = 0;
  const bool one_run = report.rows.size() == 1;
  for (const ReportRow& row : report.rows) {
    const ReportRun& run = report.runs[row.run];
    const std::vector<Figure> figures = folder_figures(run.path);
    if (figures.empty()) continue;
    ++runs_with_figures;
    out += fmt::format("<details class=figures{}><summary>{} ({} figure(s))</summary>\n{}</details>\n", one_run ? " open" : "",
                       escaped(run.name), figures.size(), figure_list(figures, base));
  }
  if (out.empty()) return "";
  return fmt::format("<h2>Figures</h2>\n<p>{} run(s) with figures.</p>\n{}", runs_with_figures, out);
}

}  // namespace

std::string render_html(const Report& report, const std::string& base_folder) {
  const fs::path base = fs::absolute(base_folder).lexically_normal();
  std::string title = base.filename().string();
  if (title.empty()) title = base.parent_path().filename().string();
  std::string body = fmt::format("<h1>colearn report: {}</h1>\n<p>{} run(s){}.</p>\n", escaped(title), report.runs.size(),
                                 report.at == "last" ? std::string() : ", metrics at " + escaped(report.at));
  if (!report.group_by.empty()) body += groups_table(report);
  body += fmt::format(
      "<h2>Runs</h2>\n<p><input id=filter type=search placeholder=\"filter rows: any text of a row\" size=40> "
      "<span id=shown></span></p>\n{}",
      runs_table(report, base));
  const std::string footer = detail::footer_text(report);
  if (!footer.empty()) body += "<pre class=notes>" + escaped(footer) + "</pre>\n";
  body += figures_section(report, base);
  return detail::html_page("colearn report: " + escaped(title), body);
}

std::string write_html_report(ReportOptions options, const std::string& folder) {
  options.paths = {folder};
  options.format = "html";
  const std::string file = (fs::path(folder) / "report.html").string();
  run::write_file_atomic(file, render_html(build_report(options), folder));
  return file;
}

}  // namespace colearn::host::report
