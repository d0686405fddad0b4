// The crater analysis's outputs (host/analysis/crater_analysis.h): summary.json's "crater"
// section (NaN as null) and the CSV files of write_crater_outputs(), each written atomically.
#include <cmath>
#include <cstdio>
#include <string>

#include "host/analysis/crater_steps.h"
#include "host/common/atomic_file.h"

namespace odem {

using crater::kNaN;

namespace {

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
nlohmann::json xy(double x, double y) { return nlohmann::json::array({num(x), num(y)}); }
nlohmann::json xyz(Vec3 v) { return nlohmann::json::array({num(v.x), num(v.y), num(v.z)}); }

std::string fmt(double v) {
  if (std::isnan(v)) return "nan";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

class Csv {
 public:
  explicit Csv(const std::string& header) : text_(header + "\n") {}
  Csv& operator<<(double v) { return cell(fmt(v)); }
  Csv& operator<<(int64_t v) { return cell(std::to_string(v)); }
  Csv& end() {
    text_ += '\n';
    first_ = true;
    return *this;
  }
  const std::string& text() const { return text_; }

 private:
  Csv& cell(const std::string& s) {
    if (!first_) text_ += ',';
    text_ += s;
    first_ = false;
    return *this;
  }
  std::string text_;
  bool first_ = true;
};

std::string topography_csv(const TopographyMap& t) {
  Csv c("x,y,elevation,y_paper");
  for (int j = 0; j < t.ny; ++j)
    for (int i = 0; i < t.nx; ++i) {
      const double e = t.at(i, j);
      if (std::isnan(e)) continue;
      (c << t.cx(i) << t.cy(j) << e << -e).end();
    }
  return c.text();
}

std::string hist_csv(const Histogram1D& h, const std::string& name) {
  Csv c(name + "_lo," + name + "_hi,count");
  for (std::size_t k = 0; k < h.counts.size(); ++k)
    (c << h.lo + k * h.width << h.lo + (k + 1) * h.width << h.counts[k]).end();
  return c.text();
}

}  // namespace

nlohmann::json to_json(const CraterMetrics& m) {
  nlohmann::json rim = nlohmann::json::array();
  nlohmann::json frags = nlohmann::json::array();
  for (std::size_t k = 0; k < m.fragments.size() && k < 10; ++k) {
    const Fragment& f = m.fragments[k];
    frags.push_back({{"size", f.size}, {"center_of_mass", xyz(f.com)}, {"r", num(f.r)},
                     {"theta_deg", num(f.theta)}, {"depth", num(f.depth)}});
  }
  return {
      {"sign_convention",
       "z up in odem; every depth is the paper's y (pointing down, 0 at the undisturbed surface, "
       "> 0 below it); heights and elevations are z-up (> 0 above the surface)"},
      {"surface_z", num(m.surface_z)},
      {"cell", num(m.cell)},
      {"container_radius", num(m.container_radius)},
      {"nominal_center", xy(m.nominal_center.x, m.nominal_center.y)},
      {"metrics_include_projectile", m.metrics_include_projectile},
      {"crater_found", m.crater_found},
      {"center", xy(m.center_x, m.center_y)},
      {"lowest_point", xy(m.lowest_x, m.lowest_y)},
      {"depth", num(m.depth)},
      {"depth_bed_only", num(m.depth_bed_only)},
      {"depth_at_center", num(m.depth_at_center)},
      {"rim_height", num(m.rim_height)},
      {"rim_height_mean", num(m.rim_height_mean)},
      {"diameter", num(m.diameter)},
      {"diameter_method", m.diameter_method},
      {"fit_diameter", num(m.fit_diameter)},
      {"fit_rms", num(m.fit_rms)},
      {"fit_points", m.fit_points},
      {"rim_points", m.rim.size()},
      {"fit_center", xy(m.fit_center_x, m.fit_center_y)},
      {"equivalent_diameter", num(m.equivalent_diameter)},
      {"depression_equivalent_diameter", num(m.depression_equivalent_diameter)},
      {"asymmetry", num(m.asymmetry)},
      {"projectile_grains", m.projectile_grains},
      {"projectile_center_of_mass", xyz(m.projectile_com)},
      {"penetration_depth", num(m.penetration_depth)},
      {"deepest_grain_depth", num(m.deepest_grain_depth)},
      {"deepest_grain_bottom_depth", num(m.deepest_grain_bottom_depth)},
      {"bonds", m.bonds},
      {"broken_bonds", m.broken_bonds},
      {"broken_bond_percent", num(m.broken_bond_percent)},
      {"fragment_count", m.fragment_count},
      {"largest_fragment", m.largest_fragment},
      {"largest_fragment_fraction", num(m.largest_fragment_fraction)},
      {"single_grains", m.single_grains},
      {"largest_fragments", frags},
      {"most_probable_radius", num(m.most_probable_radius)},
      {"r_bin", m.hist_r.counts.empty() ? nlohmann::json() : num(m.hist_r.width)},
      {"most_probable_depth", num(m.most_probable_depth)},
      {"depth_bin", m.hist_depth.counts.empty() ? nlohmann::json() : num(m.hist_depth.width)},
      {"theta_bin_deg", m.hist_theta.counts.empty() ? nlohmann::json() : num(m.hist_theta.width)},
      {"packing",
       {{"floor_z", num(m.floor_z)},
        {"height", num(m.bottom_height)},
        {"radius", num(m.packing_region_radius)},
        {"before", num(m.packing_before)},
        {"after", num(m.packing_after)},
        {"change_percent", num(m.packing_change_percent)}}},
  };
}

void write_crater_outputs(const std::string& dir, const CraterMetrics& m, const TopographyMap& with,
                          const TopographyMap& without) {
  ensure_directory(dir);
  auto put = [&](const std::string& name, const std::string& text) {
    write_file_atomically(dir + "/" + name, text);
  };
  put("crater.json", to_json(m).dump(2) + "\n");
  put("topography_with_projectile.csv", topography_csv(with));
  put("topography_bed_only.csv", topography_csv(without));

  const double cx = std::isnan(m.center_x) ? m.nominal_center.x : m.center_x;
  const double cy = std::isnan(m.center_y) ? m.nominal_center.y : m.center_y;
  for (int axis = 0; axis < 2; ++axis) {
    const CraterProfile pw = profile(with, cx, cy, axis), pb = profile(without, cx, cy, axis);
    Csv c("r,elevation_with,elevation_bed_only,y_paper_with,y_paper_bed_only");
    for (std::size_t k = 0; k < pw.s.size(); ++k) {
      const double eb = k < pb.elevation.size() ? pb.elevation[k] : kNaN;
      (c << pw.s[k] << pw.elevation[k] << eb << -pw.elevation[k] << -eb).end();
    }
    put(axis == 0 ? "profile_x.csv" : "profile_y.csv", c.text());
  }

  {
    Csv c("theta_deg,r,x,y,elevation,residual");
    for (const RimPoint& p : m.rim) (c << p.theta << p.r << p.x << p.y << p.elevation << p.residual).end();
    put("rim_points.csv", c.text());
  }
  {
    Csv c("id,x,y,z,radius,r,theta_deg,depth");
    for (const ProjectileGrain& g : m.grains)
      (c << g.id << g.position.x << g.position.y << g.position.z << g.radius << g.r << g.theta << g.depth)
          .end();
    put("projectile_grains.csv", c.text());
  }
  {
    Csv c("rank,size,x,y,z,r,theta_deg,depth");
    for (std::size_t k = 0; k < m.fragments.size(); ++k) {
      const Fragment& f = m.fragments[k];
      (c << static_cast<int64_t>(k + 1) << f.size << f.com.x << f.com.y << f.com.z << f.r << f.theta
         << f.depth)
          .end();
    }
    put("fragments.csv", c.text());
  }
  put("projectile_hist_r.csv", hist_csv(m.hist_r, "r"));
  put("projectile_hist_theta.csv", hist_csv(m.hist_theta, "theta"));
  put("projectile_hist_depth.csv", hist_csv(m.hist_depth, "depth"));
  {
    const Histogram2D& h = m.hist_r_theta;
    Csv c("r_lo,r_hi,theta_lo,theta_hi,count");
    for (int ir = 0; ir < h.nr; ++ir)
      for (int it = 0; it < h.ntheta; ++it)
        (c << h.r_lo + ir * h.r_width << h.r_lo + (ir + 1) * h.r_width << h.theta_lo + it * h.theta_width
           << h.theta_lo + (it + 1) * h.theta_width
           << h.counts[static_cast<std::size_t>(ir) * h.ntheta + it])
            .end();
    put("projectile_hist_r_theta.csv", c.text());
  }
}
}  // namespace odem
