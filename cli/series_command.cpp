// `shearbox series`: the jobs of a test series side by side, one engine thread each, then the
// envelope (api/series_envelope.hpp) beside their folders.
#include "series_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "analysis/envelope.hpp"
#include "api/job_runner.hpp"
#include "api/series_envelope.hpp"
#include "api/series_spec.hpp"
#include "cli_common.hpp"
#include "plots/envelope_plot.hpp"
#include "server/run_eta.hpp"

namespace shearbox {

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr const char* kSeriesUsage =
    "usage: shearbox series --normal-stresses S1,S2,S3[,...] [--preset A..K] [--spec FILE.json]\n"
    "                       [--set path=value ...] [--out DIR] [--jobs N]\n"
    "\n"
    "Runs a test series: one direct shear test per normal stress (3 to 10 distinct values, kPa)\n"
    "on the spec that --preset, --spec and --set give (as for `shearbox run`, without\n"
    "test.normal_stress_kPa), N at a time (default: one per core), each on one engine thread.\n"
    "Writes DIR/<stress>kPa/result.json and curves.csv per test, and the failure envelope\n"
    "(peak and critical state: phi_deg, cohesion_kPa, r2, standard errors, the line through the\n"
    "origin, the points) as DIR/envelope.json and DIR/envelope.csv, and its plot as\n"
    "DIR/plots/envelope.svg. Default DIR:\n"
    "shearbox-series. Exit status: 0 done, 2 invalid spec, 1 a run failed, 130 interrupted.\n";

// DIR/plots/envelope.svg, the server's GET /v1/series/{id}/plots/envelope.svg. Always written
// (one small file): the series command takes no --plots, and its tests' folders hold no plots.
bool write_envelope_plot(const json& envelope, const std::string& dir) {
  const std::optional<std::string> svg = plots::draw_envelope(envelope);
  if (!svg) return true;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  std::ofstream out(dir + "/envelope.svg");
  out << *svg;
  return static_cast<bool>(out);
}

// "100,300,500" -> the JSON array the series request takes (a bad entry stays a string, for
// the spec's own error message).
json stress_list(const std::string& text) {
  json list = json::array();
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    try {
      std::size_t used = 0;
      const double v = std::stod(item, &used);
      list.push_back(used == item.size() ? json(v) : json(item));
    } catch (const std::exception&) {
      list.push_back(item);
    }
  }
  return list;
}

// One line for the whole series: the mean of the jobs' run fractions (server/run_eta.hpp's,
// which the service shows as overall_fraction), how many have finished, and the longest eta of
// the running ones.
class SeriesProgress {
 public:
  explicit SeriesProgress(const std::vector<JobSpec>& jobs) : tty_(isatty(fileno(stderr)) != 0) {
    for (const JobSpec& s : jobs) {
      etas_.emplace_back(estimated_shear_steps(s), expected_preparations(s) * kPrepStepsTypical);
      fractions_.push_back(0.0);
      left_.emplace_back();
    }
    starts_.assign(jobs.size(), Clock::now());
  }
  void started(std::size_t k) {
    std::lock_guard lock(mutex_);
    starts_[k] = Clock::now();
  }
  void report(std::size_t k, const Progress& p) {
    std::lock_guard lock(mutex_);
    const double elapsed = std::chrono::duration<double>(Clock::now() - starts_[k]).count();
    left_[k] = etas_[k].update(p.stage, std::clamp(p.fraction, 0.0, 1.0), p.step, elapsed);
    fractions_[k] = etas_[k].overall_fraction();
    print();
  }
  void finished(std::size_t k) {
    std::lock_guard lock(mutex_);
    fractions_[k] = 1.0;
    left_[k].reset();
    ++done_;
    print();
    if (tty_ && done_ == fractions_.size()) std::fputc('\n', stderr);
  }

 private:
  void print() {
    double sum = 0.0, eta = 0.0;
    for (std::size_t k = 0; k < fractions_.size(); ++k) {
      sum += fractions_[k];
      if (left_[k]) eta = std::max(eta, *left_[k]);
    }
    const int percent = static_cast<int>(100.0 * sum / static_cast<double>(fractions_.size()));
    if (tty_) {
      std::fprintf(stderr, "\rseries [%-25s] %3d%%  %zu/%zu done  eta %.0f s   ",
                   std::string(static_cast<std::size_t>(percent / 4), '#').c_str(), percent, done_,
                   fractions_.size(), eta);
      std::fflush(stderr);
    } else if (percent / 10 != decile_ || done_ != shown_done_) {
      decile_ = percent / 10;
      shown_done_ = done_;
      std::fprintf(stderr, "series %d%% (%zu/%zu done)\n", decile_ * 10, done_, fractions_.size());
    }
  }

  bool tty_;
  std::mutex mutex_;
  std::vector<server::RunEta> etas_;
  std::vector<double> fractions_;
  std::vector<std::optional<double>> left_;
  std::vector<Clock::time_point> starts_;
  std::size_t done_ = 0, shown_done_ = 0;
  int decile_ = -1;
};

// The outcome of one job of the series.
struct JobSlot {
  std::optional<JobOutput> output;
  std::optional<json> failure;  // the problem document of a failed run
};

// Runs every job, `parallel` at a time, each on one engine thread.
std::vector<JobSlot> run_all(const SeriesSpec& series, int parallel, SeriesProgress& bar) {
  std::vector<JobSlot> slots(series.jobs.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t k = next++; k < series.jobs.size(); k = next++) {
      if (interrupt_flag().load()) return;
      bar.started(k);
      RunControl control;
      control.cancel = &interrupt_flag();
      control.max_particle_steps = JobLimits{}.run_budget();
      control.on_progress = [&bar, k](const Progress& p) { bar.report(k, p); };
      try {
        slots[k].output = run_job(series.jobs[k], control, 1);
      } catch (const JobFailed& e) {
        slots[k].failure = e.problem();
        interrupt_flag() =
            true;  // the envelope needs every test: stop the others (as the service does)
      }
      if (slots[k].output) bar.finished(k);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < parallel; ++t) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  return slots;
}

void print_envelope(const json& envelope) {
  for (const char* state : {"peak", "critical"}) {
    const json& e = envelope[state];
    if (!e.is_object()) continue;
    std::printf("%s: phi' %.2f deg, c' %.2f kPa (r2 %.4f; through the origin %.2f deg)\n", state,
                e["phi_deg"].get<double>(), e["cohesion_kPa"].get<double>(), e["r2"].get<double>(),
                e["through_origin"]["phi_deg"].get<double>());
  }
}

}  // namespace

int series_command(int argc, char** argv) {
  SpecOptions options;
  std::string out_dir = "shearbox-series", stresses;
  int parallel = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&]() -> std::string {
      if (k + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++k];
    };
    try {
      if (a == "--help" || a == "-h") {
        std::fputs(kSeriesUsage, stdout);
        return 0;
      } else if (options.take(a, value)) {
      } else if (a == "--normal-stresses") {
        stresses = value();
      } else if (a == "--out") {
        out_dir = value();
      } else if (a == "--jobs") {
        parallel = std::stoi(value());
        if (parallel < 1 || parallel > 64)
          return usage_problem("--jobs must be 1 to 64", kSeriesUsage);
      } else {
        return usage_problem("unknown option '" + a + "'", kSeriesUsage);
      }
    } catch (const std::invalid_argument& e) {
      return usage_problem(e.what(), kSeriesUsage);
    } catch (const std::out_of_range& e) {
      return usage_problem(std::string("--jobs: ") + e.what(), kSeriesUsage);
    }
  }
  if (stresses.empty()) return usage_problem("--normal-stresses is required", kSeriesUsage);
  SeriesSpec series;
  try {
    json request = build_request(options);
    request["normal_stresses_kPa"] = stress_list(stresses);
    series = parse_series_spec(request);
  } catch (const std::invalid_argument& e) {
    return usage_problem(e.what(), kSeriesUsage);
  } catch (const SpecError& e) {
    return spec_problem(e, "series spec");
  }

  cancel_on_sigint();
  SeriesProgress bar(series.jobs);
  const auto t0 = Clock::now();
  const std::vector<JobSlot> slots =
      run_all(series, std::min<int>(parallel, static_cast<int>(series.jobs.size())), bar);
  // The finished tests' folders first, so that a failure or Ctrl-C keeps what was done.
  std::vector<SeriesMember> members;
  for (std::size_t k = 0; k < slots.size(); ++k) {
    if (!slots[k].output) continue;
    const double stress = series.normal_stresses_kPa[k];
    const std::string dir = out_dir + "/" + stress_folder_name(stress);
    if (!write_job_files(dir, series.jobs[k], *slots[k].output)) return io_problem(dir);
    members.push_back({std::nullopt, stress, slots[k].output->parameters});
  }
  for (std::size_t k = 0; k < slots.size(); ++k) {
    if (!slots[k].failure) continue;
    json doc = *slots[k].failure;
    doc["normal_stress_kPa"] = series.normal_stresses_kPa[k];
    std::fprintf(stderr, "\nthe test at %g kPa failed:\n", series.normal_stresses_kPa[k]);
    return print_problem(1, doc);
  }
  if (members.size() != slots.size()) {
    std::fputs("\ncancelled\n", stderr);
    return 130;
  }
  const json envelope = envelope_document(members);
  json doc = {{"series", to_json(series)}, {"envelope", envelope}};
  std::ofstream(out_dir + "/envelope.json") << doc.dump(2) << "\n";
  std::ofstream csv(out_dir + "/envelope.csv");
  csv << envelope_csv(envelope);
  if (!csv) return io_problem(out_dir + "/envelope.csv");
  if (!write_envelope_plot(envelope, out_dir + "/plots")) return io_problem(out_dir + "/plots");
  print_envelope(envelope);
  std::printf("%zu tests in %.0f s; results in %s/\n", slots.size(),
              std::chrono::duration<double>(Clock::now() - t0).count(), out_dir.c_str());
  return 0;
}

}  // namespace shearbox
