#include "solver/initial.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include "core/convolve.h"

namespace dm {

SensorRoles FindRoles(const Rig& rig) {
  SensorRoles roles;
  double best_fg_blur = -1.0, best_bg_blur = -1.0;
  for (int s = 0; s < static_cast<int>(rig.sensors.size()); ++s) {
    const Sensor& sensor = rig.sensors[s];
    const bool fg_sharp = sensor.fg_radius < 0.5, bg_sharp = sensor.bg_radius < 0.5;
    // the pinhole: the sensor with the least blur overall (a real one blurs the far plane a little)
    if (fg_sharp && (roles.pinhole < 0 || sensor.bg_radius < rig.sensors[roles.pinhole].bg_radius))
      roles.pinhole = s;
    if (fg_sharp && !bg_sharp && s != roles.pinhole && sensor.bg_radius > best_bg_blur) {
      roles.foreground_focused = s;
      best_bg_blur = sensor.bg_radius;
    }
    if (!fg_sharp && bg_sharp && sensor.fg_radius > best_fg_blur) {
      roles.background_focused = s;
      best_fg_blur = sensor.fg_radius;
    }
  }
  return roles;
}

namespace {

// Fills the pixels where `known` is 0 from those where it is 1 (OpenCV Telea
// inpainting per channel); all pixels keep their value where known.
void Paint(std::vector<float>* image, int H, int W, int C, const std::vector<uint8_t>& known) {
  const bool any_known = std::find(known.begin(), known.end(), 1) != known.end();
  if (!any_known) return;
  cv::Mat mask(H, W, CV_8U);
  for (int i = 0; i < H * W; ++i) mask.data[i] = known[i] ? 0 : 255;
  if (cv::countNonZero(mask) == 0) return;
  // Inpainting cost grows with the hole's area: paint at a reduced size and
  // blend the result in, which keeps large unknown regions cheap.
  const int factor = std::max(1, std::min(H, W) / 120);
  for (int c = 0; c < C; ++c) {
    cv::Mat channel(H, W, CV_32F);
    for (int i = 0; i < H * W; ++i) channel.at<float>(i) = (*image)[static_cast<size_t>(i) * C + c];
    cv::Mat small_channel, small_mask, painted;
    if (factor > 1) {
      cv::resize(channel, small_channel, cv::Size(W / factor, H / factor), 0, 0, cv::INTER_AREA);
      cv::resize(mask, small_mask, small_channel.size(), 0, 0, cv::INTER_NEAREST);
      cv::inpaint(small_channel, small_mask, painted, 3, cv::INPAINT_TELEA);
      cv::resize(painted, painted, cv::Size(W, H), 0, 0, cv::INTER_LINEAR);
    } else {
      cv::inpaint(channel, mask, painted, 3, cv::INPAINT_TELEA);
    }
    for (int i = 0; i < H * W; ++i)
      if (!known[i]) (*image)[static_cast<size_t>(i) * C + c] = std::clamp(painted.at<float>(i), 0.0f, 1.0f);
  }
}

// alpha from I = alpha F + (1 - alpha) B, least squares over channels.
float PinholeAlpha(const float* I, const float* F, const float* B, int C) {
  double num = 0, den = 1e-6;
  for (int c = 0; c < C; ++c) {
    const double d = F[c] - B[c];
    num += (I[c] - B[c]) * d;
    den += d * d;
  }
  return static_cast<float>(std::clamp(num / den, 0.0, 1.0));
}

// What the start's stages share: the frame, the sensors' roles and which pixels the trimap knows.
struct StartFrame {
  int H = 0, W = 0, C = 0;
  size_t n = 0;
  SensorRoles roles;
  const float* pinhole = nullptr;
  const float* bg_sensor = nullptr;  // the background-focused sensor (the pinhole when the rig has none)
  std::vector<uint8_t> fg_known, bg_known;
};

StartFrame MakeStartFrame(const MattingInput& in) {
  StartFrame f;
  f.H = in.height;
  f.W = in.width;
  f.C = in.channels;
  f.n = static_cast<size_t>(f.H) * f.W;
  f.roles = FindRoles(in.rig);
  f.pinhole = in.images[f.roles.pinhole >= 0 ? f.roles.pinhole : 0];
  f.bg_sensor = f.roles.background_focused >= 0 ? in.images[f.roles.background_focused] : f.pinhole;
  f.fg_known.resize(f.n);
  f.bg_known.resize(f.n);
  for (size_t i = 0; i < f.n; ++i) {
    f.fg_known[i] = in.trimap[i] == kTrimapForeground;
    f.bg_known[i] = in.trimap[i] == kTrimapBackground;
  }
  return f;
}

// Pixels within `grow` of one where `mask` is false (elliptic dilation of !mask).
cv::Mat Near(const std::vector<uint8_t>& mask, int H, int W, int grow) {
  cv::Mat open(H, W, CV_8U), near;
  for (int i = 0; i < H * W; ++i) open.data[i] = mask[i] ? 0 : 255;
  cv::dilate(open, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * grow + 1, 2 * grow + 1)));
  return near;
}

// Known pixels' alpha (0 / 1), F = pinhole, B from the sensors, and which values are free.
void KnownValuesAndFreedom(const MattingInput& in, const StartFrame& f, Unknowns* u) {
  double max_radius = 0.0;
  for (const Sensor& s : in.rig.sensors) max_radius = std::max({max_radius, s.fg_radius, s.bg_radius});
  const int grow = static_cast<int>(std::ceil(max_radius)) + 1;
  // Foreground pixels whose background can reach the data: within the blur of a non-foreground pixel.
  const cv::Mat near_open = Near(f.fg_known, f.H, f.W, grow);
  // A real pinhole blurs the background a little: then the known background
  // comes from the background-focused sensor, free near anything not background
  // (where that sensor also sees the blurred foreground).
  const bool pinhole_blurs_bg = f.roles.pinhole >= 0 && in.rig.sensors[f.roles.pinhole].bg_radius >= 0.5 &&
                                f.roles.background_focused >= 0;
  const cv::Mat near_not_bg = Near(f.bg_known, f.H, f.W, grow);
  const int C = f.C;
  float* alpha = u->alpha();
  float* F = u->fg();
  float* B = u->bg();
  for (size_t i = 0; i < f.n; ++i) {
    const bool unknown = !f.fg_known[i] && !f.bg_known[i];
    alpha[i] = f.fg_known[i] ? 1.0f : 0.0f;
    for (int c = 0; c < C; ++c) {
      const float p = std::clamp(f.pinhole[i * C + c], 0.0f, 1.0f);
      F[i * C + c] = p;
      B[i * C + c] = f.bg_known[i] && !pinhole_blurs_bg ? p : std::clamp(f.bg_sensor[i * C + c], 0.0f, 1.0f);
    }
    u->free[u->layout.alpha(i)] = unknown;
    for (int c = 0; c < C; ++c) {
      u->free[u->layout.fg(i, c)] = unknown;
      u->free[u->layout.bg(i, c)] = unknown || (f.fg_known[i] && near_open.data[i]) ||
                                    (pinhole_blurs_bg && f.bg_known[i] && near_not_bg.data[i]);
    }
  }
}

// F0: known foreground painted outward.  B0: behind known foreground, the
// background painted inward (returned: the estimate path falls back on it);
// in the unknown region the background-focused sensor, corrected later.
std::vector<float> PaintLayers(const StartFrame& f, Unknowns* u) {
  const size_t nc = f.n * f.C;
  float* F = u->fg();
  float* B = u->bg();
  std::vector<float> F0(F, F + nc);
  Paint(&F0, f.H, f.W, f.C, f.fg_known);
  std::vector<uint8_t> not_fg_known(f.n);
  for (size_t i = 0; i < f.n; ++i) not_fg_known[i] = !f.fg_known[i];
  std::vector<float> B_painted(B, B + nc);
  Paint(&B_painted, f.H, f.W, f.C, not_fg_known);
  std::copy(F0.begin(), F0.end(), F);
  for (size_t i = 0; i < f.n; ++i)
    if (f.fg_known[i]) {
      for (int c = 0; c < f.C; ++c) {
        F[i * f.C + c] = std::clamp(f.pinhole[i * f.C + c], 0.0f, 1.0f);
        B[i * f.C + c] = B_painted[i * f.C + c];
      }
    }
  return B_painted;
}

// D = I_B - I_B (x) disk(r_B): the background's texture at the scale the
// foreground-focused sensor blurs it (H x W x C).
std::vector<float> BackgroundDetail(const MattingInput& in, const SensorRoles& roles, int threads) {
  const int H = in.height, W = in.width, C = in.channels;
  const float* bg_sensor = in.images[roles.background_focused];
  const DiskKernel g = DiskKernel::Make(in.rig.sensors[roles.foreground_focused].bg_radius);
  std::vector<float> detail(static_cast<size_t>(H) * W * C);
  DiskFilter(ConstImageView(bg_sensor, H, W, C), g, ImageView{detail.data(), H, W, C}, threads);
  for (size_t k = 0; k < detail.size(); ++k) detail[k] = bg_sensor[k] - detail[k];
  return detail;
}

// BackgroundTexture's value for a windowed |D|^2 of d2 over C channels: 1/2
// at 1e-3 per channel.
double TextureShare(double d2, int C) { return d2 / (d2 + 1e-3 * C); }

// The Gaussian-windowed |D|^2 (H x W).
cv::Mat WindowedDetailEnergy(const std::vector<float>& detail, int H, int W, int C) {
  cv::Mat energy(H, W, CV_32F);
  for (int i = 0; i < H * W; ++i) {
    double sum = 0.0;
    for (int c = 0; c < C; ++c) sum += double(detail[size_t(i) * C + c]) * detail[size_t(i) * C + c];
    energy.at<float>(i) = static_cast<float>(sum);
  }
  cv::GaussianBlur(energy, energy, cv::Size(0, 0), 1.0);
  return energy;
}

// InitialEstimate::kDefocus: I_P - I_F = (1 - alpha)(B - B (x) g), and the
// background-focused sensor shows B - B (x) g as D (BackgroundDetail): per
// pixel, least squares over channels in a small window, trusted as far as D
// has texture (BackgroundTexture).
void DefocusAlpha(const MattingInput& in, const SolveOptions& options, const StartFrame& f, Unknowns* u) {
  const int H = f.H, W = f.W, C = f.C;
  const size_t n = f.n;
  float* alpha = u->alpha();
  const std::vector<float> detail = BackgroundDetail(in, f.roles, options.num_threads);
  const float* fg_sensor = in.images[f.roles.foreground_focused];
  cv::Mat num(H, W, CV_32F);
  for (size_t i = 0; i < n; ++i) {
    double a = 0;
    for (int c = 0; c < C; ++c) a += (f.pinhole[i * C + c] - fg_sensor[i * C + c]) * detail[i * C + c];
    num.at<float>(static_cast<int>(i)) = static_cast<float>(a);
  }
  cv::GaussianBlur(num, num, cv::Size(0, 0), 1.0);
  const cv::Mat den = WindowedDetailEnergy(detail, H, W, C);
  // Where the background has no texture the data barely constrain alpha
  // (B can absorb it).  There the start is the caller's untextured_alpha,
  // else with paint_untextured it continues the trusted estimates and the
  // known regions around it (painted), so that a large smooth patch of
  // foreground starts opaque and one of background clear, else a neutral 1/2.
  std::vector<double> trust(n, 1.0), estimate(alpha, alpha + n);
  std::vector<uint8_t> trusted(n, 1);
  for (size_t i = 0; i < n; ++i) {
    if (!u->free[u->layout.alpha(i)]) continue;
    const double d2 = den.at<float>(static_cast<int>(i));
    const double open = std::clamp(num.at<float>(static_cast<int>(i)) / (d2 + 1e-12), 0.0, 1.0);
    trust[i] = TextureShare(d2, C);
    estimate[i] = 1.0 - open;
    trusted[i] = trust[i] >= 0.5;
  }
  std::vector<float> fill(n, 0.5f);
  if (in.untextured_alpha) {
    fill.assign(in.untextured_alpha, in.untextured_alpha + n);
  } else if (options.paint_untextured) {
    fill.assign(estimate.begin(), estimate.end());
    if (std::find(trusted.begin(), trusted.end(), 0) != trusted.end()) Paint(&fill, H, W, 1, trusted);
  }
  for (size_t i = 0; i < n; ++i)
    if (u->free[u->layout.alpha(i)])
      alpha[i] = static_cast<float>(trust[i] * estimate[i] + (1.0 - trust[i]) * fill[i]);
}

// InitialEstimate::kEstimate: alpha from the pinhole given F and B, then
// B = (I_B - (alpha F) (x) h) / (1 - alpha (x) h) where enough background
// shows (B_painted elsewhere), three rounds.
void AlternateAlphaAndBackground(const MattingInput& in, const SolveOptions& options, const StartFrame& f,
                                 const std::vector<float>& B_painted, Unknowns* u) {
  const int H = f.H, W = f.W, C = f.C;
  const size_t n = f.n;
  float* alpha = u->alpha();
  float* F = u->fg();
  float* B = u->bg();
  const bool can_correct = f.roles.background_focused >= 0;
  const DiskKernel h = DiskKernel::Make(can_correct ? in.rig.sensors[f.roles.background_focused].fg_radius : 0.0);
  std::vector<float> packed(n * (C + 1)), blurred(n * (C + 1));
  for (int round = 0; round < 3; ++round) {
    for (size_t i = 0; i < n; ++i)
      if (u->free[u->layout.alpha(i)]) alpha[i] = PinholeAlpha(f.pinhole + i * C, F + i * C, B + i * C, C);
    if (!can_correct || round == 2) break;
    for (size_t i = 0; i < n; ++i) {
      for (int c = 0; c < C; ++c) packed[i * (C + 1) + c] = alpha[i] * F[i * C + c];
      packed[i * (C + 1) + C] = alpha[i];
    }
    DiskFilter(ConstImageView(packed.data(), H, W, C + 1), h, ImageView{blurred.data(), H, W, C + 1},
               options.num_threads);
    for (size_t i = 0; i < n; ++i) {
      if (f.fg_known[i] || f.bg_known[i]) continue;
      const float open = 1.0f - blurred[i * (C + 1) + C];
      for (int c = 0; c < C; ++c) {
        const float estimate = open > 0.25f
            ? (f.bg_sensor[i * C + c] - blurred[i * (C + 1) + c]) / open : B_painted[i * C + c];
        B[i * C + c] = std::clamp(estimate, 0.0f, 1.0f);
      }
    }
  }
}

}  // namespace

std::vector<float> BackgroundTexture(const MattingInput& in, int threads) {
  const SensorRoles roles = FindRoles(in.rig);
  const size_t n = static_cast<size_t>(in.height) * in.width;
  std::vector<float> texture(n, 0.0f);
  if (roles.foreground_focused < 0 || roles.background_focused < 0) return texture;
  const cv::Mat energy = WindowedDetailEnergy(BackgroundDetail(in, roles, threads), in.height, in.width,
                                              in.channels);
  for (size_t i = 0; i < n; ++i)
    texture[i] = static_cast<float>(TextureShare(energy.at<float>(static_cast<int>(i)), in.channels));
  return texture;
}

Unknowns InitialUnknowns(const MattingInput& in, const SolveOptions& options) {
  const StartFrame f = MakeStartFrame(in);
  Unknowns u;
  u.layout = UnknownLayout{f.H, f.W, f.C};
  u.values.assign(u.layout.size(), 0.0f);
  u.free.assign(u.layout.size(), 0);
  KnownValuesAndFreedom(in, f, &u);

  if (options.initial == InitialEstimate::kNoise) {
    std::mt19937 rng(static_cast<unsigned>(options.seed));
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    for (size_t k = 0; k < u.values.size(); ++k)
      if (u.free[k]) u.values[k] = uniform(rng);
    return u;
  }
  const std::vector<float> B_painted = PaintLayers(f, &u);
  if (options.initial == InitialEstimate::kNeutral) {
    // alpha 0.5; B in the unknown region straight from the background-focused sensor.
    float* alpha = u.alpha();
    for (size_t i = 0; i < f.n; ++i)
      if (u.free[u.layout.alpha(i)]) alpha[i] = 0.5f;
    return u;
  }
  if (options.initial == InitialEstimate::kDefocus && f.roles.foreground_focused >= 0 &&
      f.roles.background_focused >= 0 && f.roles.pinhole >= 0) {
    DefocusAlpha(in, options, f, &u);
    return u;
  }
  AlternateAlphaAndBackground(in, options, f, B_painted, &u);
  return u;
}

}  // namespace dm
