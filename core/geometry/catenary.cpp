#include "core/geometry/catenary.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace tetherplan {
namespace {

// Below this horizontal span (relative to L) the rope is treated as hanging straight down; the
// catenary parameter a would underflow towards zero and cosh(b/a) overflow.
constexpr double kVerticalSpanRatio = 1e-9;

// ---- SolveSinhcRatio: sinh(A)/A = 1 + rho --------------------------------------------------
//
// No open-ended iteration: a polynomial initial guess accurate enough that one Halley step (or,
// for small rho, none) reaches full precision. The coefficients are Chebyshev (near-minimax) fits
// in high precision (mpmath.chebyfit against a high-precision root of sinh(A)/A = 1 + rho),
// rounded to double; the quoted errors are the fits' relative errors. scripts/fit_catenary_start.py
// recomputes every table below bit for bit, and the errors (--check compares with this file).
//   rho < 0.35:        A² = 6·rho + rho²·Q(rho), Q of degree 12 (fit error ≤ 4e-18 of A²), no
//                      step: A is within ~1 ulp.
//   0.35 ≤ rho < 1.4:  A0 = sqrt(rho)·G(rho − 0.875) (degree 5, ≤ 3e-7), then Halley on the
//                      power series of sinh(A)/A − 1 in y = A² (degree 8 about y = 4.1, ≤ 6e-19
//                      on y ∈ [1.9, 6.3]; the derivative fits only need ~1e-11 and ~1e-4).
//   1.4 ≤ rho < 3e9:   A0 = polynomial of degree 5 on each binade of rho/1.4 (≤ 2.6e-6), then
//                      Halley on sinh(A)/A − (1 + rho) with sinh and cosh from one exp (here
//                      sinh(A)/A ≥ 2.4, so the direct formula costs at most ~1 ulp of A).
//   beyond:            Newton on log(sinh(A)/A) (never reached from Catenary::Solve, which has
//                      rho < 1e9).
// From a relative error e, Halley's step leaves ≲ e³/4, far below an ulp here. The starting
// points are truncated to 26 (resp. 32) significant bits: then A0² is exact, and neighbouring rho
// share A0, so that A(rho) is monotone down to the ulp except where the method changes. The binade
// boundaries sit at 1.4·2^k rather than at powers of two so that "round" rho are not on them.

// Reproduced by scripts/fit_catenary_start.py, as are the tables after it.
// y = A² − 6·rho = rho²·Q(rho) for rho ∈ [0, 0.35].
constexpr double kSmallQ[13] = {-1.8,
                                0.822857142857089,
                                -0.4457142857056313,
                                0.26486382134450226,
                                -0.1668932486465161,
                                0.10950605569721068,
                                -0.07401258431352163,
                                0.0511394944829596,
                                -0.03579453403863303,
                                0.02475943873115837,
                                -0.015759804667368496,
                                0.007855195083061609,
                                -0.002153048815982932};
// A/sqrt(rho) as a polynomial in rho − 0.875 for rho ∈ [0.35, 1.4].
constexpr double kMidGuess[6] = {2.2038721211149452,    -0.21863151294058558,
                                 0.05150358699989898,   -0.01544475740772365,
                                 0.0055155548055313775, -0.0019999815651349237};
// With f(A) = sinh(A)/A, in u = y − 4.1 for y = A² ∈ [1.9, 6.3]: (f − 1)/y, f'(A)/A and f''(A).
constexpr double kMidSinhc[9] = {
    0.20436584746243952,    0.010106427792317041,   0.00023494894811397003,
    3.1946641999772096e-06, 2.8543983004172013e-08, 1.8042736932432973e-10,
    8.493901285364199e-13,  3.0934959565277382e-15, 8.973337755342545e-18};
constexpr double kMidSinhcD1[7] = {
    0.4916044028218788,     0.04427887391895837,    0.0014882824280052541, 2.649355521574905e-05,
    2.9283734887556635e-07, 2.2073426431626996e-09, 1.2070396543349201e-11};
constexpr double kMidSinhcD2[4] = {0.8546831843564576, 0.1572443807394298, 0.008106350834680734,
                                   0.00019518034477507886};
// Binade k of s = rho·kBinadeScale (rho ∈ [1.4·2^k, 1.4·2^(k+1))): A as a polynomial in the
// mantissa t = 2·m − 3 ∈ [−1, 1) of s.
constexpr double kBinadeScale = 0.7142857142857143;  // 1/1.4
constexpr int kLargeBinades = 31;
constexpr double kLargeGuess[kLargeBinades][6] = {
    {2.888328533870596, 0.3421336686550736, -0.048080847270942986, 0.00906283011449451,
     -0.0021410759570335007, 0.0005053956226156824},
    {3.6323934527566157, 0.37079155214170595, -0.05672197417365367, 0.011472399472341377,
     -0.002885235422410041, 0.0007091461202642311},
    {4.420175253531283, 0.38482287281140454, -0.06202125258551552, 0.013178681291603276,
     -0.0034940740610948364, 0.0008932953811284937},
    {5.226016937702911, 0.38902643048293795, -0.06445490877884871, 0.014093081471266658,
     -0.003866103312622082, 0.001015420405730179},
    {6.034490206406252, 0.38799298001993227, -0.06510467189345184, 0.01444251695264134,
     -0.004036481581899188, 0.001076421472203168},
    {6.838093726178976, 0.38470643231630647, -0.0648589628159747, 0.01448040069799499,
     -0.0040835457300569976, 0.00109723126626771},
    {7.633982035972714, 0.38074921918291693, -0.0642482991232536, 0.014376657466794339,
     -0.0040694475279181306, 0.0010970681510307674},
    {8.421622250918256, 0.3768478329685959, -0.06354003742786327, 0.014222847863794148,
     -0.004030502840103818, 0.0010878394359092557},
    {9.20147586030068, 0.37328473400858936, -0.06285248073336308, 0.014062057307296066,
     -0.003984800643063372, 0.0010756884352909075},
    {9.974346881788716, 0.3701346374795507, -0.06222964988124095, 0.013912020634993917,
     -0.003940305068598638, 0.0010634140116891177},
    {10.74108941459771, 0.36738441674472455, -0.06168171427728252, 0.01377844427143524,
     -0.003899981937265476, 0.0010521221862635833},
    {11.502491315687033, 0.36498956741303373, -0.06120490040199535, 0.01366179777009694,
     -0.0038645289372481613, 0.0010421335689033747},
    {12.259238446150405, 0.36289903999861417, -0.0607906906207988, 0.013560541591228355,
     -0.003833710459836943, 0.0010334350442249515},
    {13.011913037304142, 0.3610651348044588, -0.06042979823086398, 0.013472572510519712,
     -0.003806972374219807, 0.0010258910349007916},
    {13.761004692308992, 0.35944667735890085, -0.060113709405887936, 0.013395821740986288,
     -0.0037837073971477243, 0.0010193365790433764},
    {14.506924605080151, 0.35800936268518857, -0.059835144210063376, 0.013328467174645899,
     -0.003763358101623478, 0.0010136148732577562},
    {15.2500191999811, 0.356725043467743, -0.059588070010087084, 0.013268979148272304,
     -0.0037454478603045366, 0.001008589813790962},
    {15.990581914863267, 0.35557073562236774, -0.05936755378636718, 0.013216100808644828,
     -0.0037295819451759623, 0.0010041479312252498},
    {16.728862915440278, 0.3545276526832871, -0.059169576679012605, 0.013168807845409119,
     -0.0037154378703460377, 0.0010001962943620155},
    {17.46507693305456, 0.3535803744783931, -0.05899085933601666, 0.013126266198734306,
     -0.0037027531938762354, 0.0009966592612928279},
    {18.199409533499594, 0.352716168768703, -0.05882871360739426, 0.013087794549678516,
     -0.0036913140155712624, 0.000993475248680436},
    {18.932022123283186, 0.3519244516941663, -0.058680922421213776, 0.01305283331926252,
     -0.003680945208815314, 0.0009905939271716757},
    {19.663055958009576, 0.3511963634775128, -0.05854564465783128, 0.013020919890652504,
     -0.003671502511674333, 0.000987973927056225},
    {20.392635367717684, 0.35052443590049165, -0.05842134055166967, 0.01299166911232757,
     -0.003662866267973954, 0.0009855810138995396},
    {21.120870368350968, 0.3499023313723015, -0.05830671333611368, 0.01296475804661085,
     -0.00365493652303431, 0.0009833866565409706},
    {21.847858790674223, 0.34932463734847147, -0.05820066351207096, 0.012939914041645519,
     -0.0036476291908040925, 0.0009813669079479419},
    {22.573688028006693, 0.34878670344424856, -0.05810225285294371, 0.01291690537304317,
     -0.0036408730530993966, 0.0009795015299643268},
    {23.298436481006057, 0.348284511536401, -0.05801067590778733, 0.012895533863735946,
     -0.0036346074001269574, 0.000977773306262152},
    {24.022174760062654, 0.3478145714594719, -0.05792523729157142, 0.012875629027376136,
     -0.0036287801644462265, 0.0009761675000766483},
    {24.744966692410856, 0.34737383667066535, -0.05784533346171589, 0.012857043389081313,
     -0.0036233464354199726, 0.0009746714234585988},
    {25.466870170820727, 0.3469596355935049, -0.05777043799248548, 0.012839648720669597,
     -0.00361826726834905, 0.0009732740927521391},
};

uint64_t BitsOf(double x) {
  uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return bits;
}
double FromBits(uint64_t bits) {
  double x;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}
// Clears all but the leading `bits` significant bits of a positive double.
double Truncate(double x, int bits) {
  return FromBits(BitsOf(x) & ~((uint64_t{1} << (53 - bits)) - 1));
}

// sinh(t)/t = Σ t^(2k)/(2k + 1)!, k < 8: relative truncation error < 1e-19 for |t| < 0.5.
constexpr double kSinhTaylor[8] = {
    1.0,          1.0 / 6,        1.0 / 120,          1.0 / 5040,
    1.0 / 362880, 1.0 / 39916800, 1.0 / 6227020800.0, 1.0 / 1307674368000.0};

// Estrin's scheme (c lowest degree first): short dependency chains without FMA.
double Poly4(const double* c, double x, double x2) {
  return (c[0] + c[1] * x) + (c[2] + c[3] * x) * x2;
}
double Poly6(const double* c, double x, double x2, double x4) {
  return Poly4(c, x, x2) + (c[4] + c[5] * x) * x4;
}
double Poly7(const double* c, double x, double x2, double x4) {
  return Poly4(c, x, x2) + ((c[4] + c[5] * x) + c[6] * x2) * x4;
}
double Poly9(const double* c, double x, double x2, double x4, double x8) {
  return Poly4(c, x, x2) + Poly4(c + 4, x, x2) * x4 + c[8] * x8;
}
double Poly13(const double* c, double x, double x2, double x4, double x8) {
  return (Poly4(c, x, x2) + Poly4(c + 4, x, x2) * x4) + (Poly4(c + 8, x, x2) + c[12] * x4) * x8;
}

// One Halley step for f(A) = target from A0, given f(A0) − target and f', f'' at A0.
double HalleyStep(double A0, double residual, double d1, double d2) {
  return A0 - 2 * residual * d1 / (2 * d1 * d1 - residual * d2);
}

// Newton on log(sinh(A)/A) = log_r from A, which is convex and nearly linear in A.
double NewtonOnLogSinhc(double A, double log_r) {
  for (int i = 0; i < 50; ++i) {
    const double e = std::exp(-2 * A);
    // log(sinh A / A) = A + log1p(−e^{−2A}) − log 2 − log A, stable for any A > 0.
    const double h = A + std::log1p(-e) - std::log(2.0) - std::log(A) - log_r;
    const double coth = (1 + e) / (1 - e);
    const double step = h / (coth - 1 / A);
    A -= step;
    if (!(std::abs(step) > 1e-15 * A)) break;
  }
  return A;
}

// For very large ratios.
double SolveHugeSinhcRatio(double rho) {
  const double two_r = 2 * (1 + rho);
  return NewtonOnLogSinhc(std::log(two_r) + std::log(std::log(two_r)), std::log1p(rho));
}

inline double SolveSinhcRatioInline(double rho) {
  const double s = rho * kBinadeScale;
  if (s < 0.25) {  // rho < 0.35
    const double r2 = rho * rho, r4 = r2 * r2, r8 = r4 * r4;
    // 6·rho = hi + lo exactly (4·rho and 2·rho are exact, and |4·rho| ≥ |2·rho|).
    const double hi = 4 * rho + 2 * rho;
    const double lo = (4 * rho - hi) + 2 * rho;
    return std::sqrt(hi + (lo + r2 * Poly13(kSmallQ, rho, r2, r4, r8)));
  }
  if (s < 1) {  // rho < 1.4
    const double v = rho - 0.875, v2 = v * v, v4 = v2 * v2;
    const double A0 = Truncate(std::sqrt(rho) * Poly6(kMidGuess, v, v2, v4), 26);
    const double y = A0 * A0;  // exact
    const double u = y - 4.1, u2 = u * u, u4 = u2 * u2, u8 = u4 * u4;
    const double g = y * Poly9(kMidSinhc, u, u2, u4, u8);  // sinh(A0)/A0 − 1
    const double d1 = A0 * Poly7(kMidSinhcD1, u, u2, u4);
    const double d2 = Poly4(kMidSinhcD2, u, u2);
    return HalleyStep(A0, g - rho, d1, d2);
  }
  if (s < 0x1p31) {
    const uint64_t bits = BitsOf(s);
    const int binade = static_cast<int>(bits >> 52) - 1023;  // 0 … 30
    const double t = 2 * FromBits((bits & ((uint64_t{1} << 52) - 1)) | BitsOf(1.0)) - 3;
    const double t2 = t * t, t4 = t2 * t2;
    const double A0 = Truncate(Poly6(kLargeGuess[binade], t, t2, t4), 32);
    const double e = std::exp(A0);
    const double inv_e = 1 / e, inv_a = 1 / A0;
    const double sinhc = 0.5 * (e - inv_e) * inv_a;
    const double d1 = (0.5 * (e + inv_e) - sinhc) * inv_a;
    const double d2 = sinhc - 2 * d1 * inv_a;
    return HalleyStep(A0, (sinhc - 1) - rho, d1, d2);  // sinhc − 1 is exact
  }
  return SolveHugeSinhcRatio(rho);
}

// The sag of the catenary over a span 0 < dh ≤ kVerticalSpanRatio·L, which Solve() models as
// hanging straight. The sag is not yet near its dh → 0 limit there: it approaches it only like
// 1/ln(1/dh) (the tangency point moves to the upper mount as a ratio of two logarithms), so
// returning the limit for the whole of (0, 1e-9·L] would make it jump at the threshold. a may
// underflow and cosh(b/a) overflow here, so the sag is assembled without them: it is
//   drop + m·u − a·(sqrt(1 + m²) − 1),  m = dz/dh, u = b + a·asinh(m),
// the drop z1 − z_vertex, plus the chord's rise to the tangency point u (chord slope = rope
// slope), minus the rope's rise there above its vertex. With a = dh/(2A), b = dh/2 − a·atanh(dz/L)
// and sinh(A) = r·A, the last two terms are dz/2 + dz/(2A)·(asinh(m) − atanh(dz/L) − dz/(|Δ| +
// dh)), and the drop a·(cosh(A − atanh(dz/L)) − 1) = ((L − dz) + L·q)/2 − a, where
// q = sqrt(1 + w²) − 1 with w = 2a/sqrt(L² − dz²) = 1/(A·r): no exponential of A, whose rounding
// it would amplify by A.
double NearVerticalSag(double dh, double dz, double length) {
  const double vertical_free = std::sqrt((length - dz) * (length + dz));  // sqrt(L² − dz²)
  const double distance = std::hypot(dh, dz);
  double rho = (vertical_free - dh) / dh;  // r − 1; +inf for a subnormal dh
  if (!(rho > 0)) rho = (length - distance) * (length + distance) / (dh * (vertical_free + dh));
  double A;
  if (rho < 1e9) {
    A = SolveSinhcRatio(rho);  // not inlined: this rare path must not change how Solve() inlines
  } else {                     // from log r, since r itself may overflow
    const double log_r = std::log(vertical_free) - std::log(dh);
    const double log_2r = std::log(2.0) + log_r;
    A = NewtonOnLogSinhc(log_2r + std::log(log_2r), log_r);
  }
  const double a = 0.5 * dh / A;  // may underflow to 0, harmlessly
  const double w = dh / (A * vertical_free);
  const double drop = 0.5 * ((length - dz) + length * (w * w / (std::sqrt(1 + w * w) + 1))) - a;
  const double abs_dz = std::abs(dz);
  const double atanh_slant =
      std::copysign(0.5 * std::log((length + abs_dz) / (length - abs_dz)), dz);
  // asinh(m) = ln(2|m|) + O(1/m²) for |m| > 1e8, without forming m, which may overflow.
  const double asinh_slope = abs_dz > 1e8 * dh
                                 ? std::copysign(std::log(2 * abs_dz) - std::log(dh), dz)
                                 : std::asinh(dz / dh);
  return drop + 0.5 * dz + dz / (2 * A) * (asinh_slope - atanh_slant - dz / (distance + dh));
}

}  // namespace

const char* ToString(CatenaryError error) {
  switch (error) {
    case CatenaryError::kOk:
      return "ok";
    case CatenaryError::kNonFinite:
      return "a mount coordinate or the rope length is not finite";
    case CatenaryError::kNonPositiveLength:
      return "the rope length must be positive";
    case CatenaryError::kTaut:
      return "the mounts are at least a rope length apart: the rope would be taut or torn";
    case CatenaryError::kOutOfDomain:
      return "the formation needs d > 0 and |theta| <= 90 deg";
  }
  return "unknown catenary error";
}

double SolveSinhcRatio(double rho) { return SolveSinhcRatioInline(rho); }

CatenaryError Catenary::Solve(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world,
                              double length_m, Catenary* out) {
  if (!p1_world.allFinite() || !p2_world.allFinite() || !std::isfinite(length_m)) {
    return CatenaryError::kNonFinite;
  }
  if (!(length_m > 0)) return CatenaryError::kNonPositiveLength;
  const Eigen::Vector3d delta = p2_world - p1_world;
  const double dx = delta.x(), dy = delta.y(), dz = delta.z();
  // sqrt of a sum of squares is within ~1 ulp, as hypot is, at a fraction of its cost; hypot
  // only where the squares could under- or overflow (and for dh = 0).
  const double dh2 = dx * dx + dy * dy;
  const double distance2 = dh2 + dz * dz;
  double dh, distance;
  if (dh2 > 1e-300 && distance2 < 1e300) {
    dh = std::sqrt(dh2);
    distance = std::sqrt(distance2);
  } else {
    dh = std::hypot(dx, dy);
    distance = std::hypot(dh, dz);
  }
  if (!(distance < length_m * (1 - 8 * std::numeric_limits<double>::epsilon()))) {
    // Within rounding of taut: decide with the correctly rounded hypot.
    distance = std::hypot(std::hypot(dx, dy), dz);
    if (!(distance < length_m)) return CatenaryError::kTaut;
  }

  Catenary rope;
  rope.p1_ = p1_world;
  rope.p2_ = p2_world;
  rope.length_ = length_m;
  rope.span_ = dh;
  if (dh <= kVerticalSpanRatio * length_m) {
    rope.vertical_ = true;
    // Divided, not multiplied by 1/dh, which overflows for subnormal spans.
    if (dh > 0) rope.e_u_ = Eigen::Vector3d(dx / dh, dy / dh, 0);
    rope.z_vertex_ = 0.5 * (p1_world.z() + p2_world.z() - length_m);
    *out = rope;
    return CatenaryError::kOk;
  }
  const double inv_dh = 1 / dh;
  rope.e_u_ = Eigen::Vector3d(dx * inv_dh, dy * inv_dh, 0);
  // rho = r − 1 = (sqrt(L² − dz²) − dh)/dh. With L − |dz| exact, 2a·sinh(A) = dh·(1 + rho)
  // then reproduces sqrt(L² − dz²) to rounding, which keeps the mounts on the curve for steep,
  // nearly taut ropes (from |Δ| instead, the rounding of |Δ| is amplified by L²/(L² − dz²)).
  const double vertical_free = std::sqrt((length_m - dz) * (length_m + dz));  // sqrt(L² − dz²)
  double rho = (vertical_free - dh) * inv_dh;
  if (!(rho > 0)) {
    // |Δ| < L, yet sqrt(L² − dz²) rounded onto dh: fall back on the (positive) slack.
    rho = (length_m - distance) * (length_m + distance) / (dh * (vertical_free + dh));
  }
  // atanh(dz/L) = ±½·log((L + |dz|)/(L − |dz|)): L − |dz| is exact for steep ropes, whereas
  // rounding dz/L would cost the digits of 1 − |dz|/L (and the mount heights with them). Only
  // its absolute error matters: an error δ moves b by a·δ and the far mount by L·δ (∂z(dh)/∂b =
  // −L/a), so the log of the ratio (absolute error ~eps) serves as well as log1p and is cheaper.
  // Independent of A, it overlaps with the solve.
  const double abs_dz = std::abs(dz);
  const double atanh_slant =
      std::copysign(0.5 * std::log((length_m + abs_dz) / (length_m - abs_dz)), dz);
  const double A = SolveSinhcRatioInline(rho);
  rope.a_ = dh / (2 * A);
  // b = dh/2 − a·atanh = 2a·t with t = b/(2a) = (A − atanh)/2 (as dh/(2a) = A), and
  // z_vertex = z1 − a(cosh(b/a) − 1) = z1 − 2a·sinh²(t). sinh(t) to a few ulps: from one exp
  // for |t| ≥ 0.5, else (where (e^t − e^−t)/2 would cancel) from its Taylor series to t^15.
  // Both are evaluated, to leave no branch to mispredict; neither waits for the division by A.
  const double t = 0.5 * (A - atanh_slant);
  rope.b_ = 2 * rope.a_ * t;
  const double e = std::exp(t);
  const double t2 = t * t, t4 = t2 * t2, t8 = t4 * t4;
  const double sinh_series = t * (Poly4(kSinhTaylor, t2, t4) + Poly4(kSinhTaylor + 4, t2, t4) * t8);
  const double s = std::abs(t) < 0.5 ? sinh_series : 0.5 * (e - 1 / e);
  rope.z_vertex_ = p1_world.z() - 2 * rope.a_ * s * s;
  *out = rope;
  return CatenaryError::kOk;
}

Catenary Catenary::SolveOrThrow(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world,
                                double length_m) {
  Catenary rope;
  const CatenaryError error = Solve(p1_world, p2_world, length_m, &rope);
  if (error != CatenaryError::kOk) {
    throw std::invalid_argument(std::string("catenary: ") + ToString(error) +
                                " (|p1 - p2| = " + std::to_string((p2_world - p1_world).norm()) +
                                " m, rope length = " + std::to_string(length_m) + " m)");
  }
  return rope;
}

double Catenary::HeightAt(double u_m) const {
  // z(u) − z(0) = 2a·sinh((u − 2b)/(2a))·sinh(u/(2a)): no cancellation between a·cosh and c.
  return p1_.z() + 2 * a_ * std::sinh((u_m - 2 * b_) / (2 * a_)) * std::sinh(u_m / (2 * a_));
}

double Catenary::SlopeAt(double u_m) const { return std::sinh((u_m - b_) / a_); }

double Catenary::UWithSlope(double slope) const { return b_ + a_ * std::asinh(slope); }

double Catenary::HeightWithSlope(double slope) const {
  const double root = std::sqrt(1 + slope * slope);
  return z_vertex_ + a_ * slope * slope / (root + 1);  // z_vertex + a(cosh − 1)
}

Eigen::Vector2d Catenary::PointWithNormal(double n_u, double n_w) const {
  // slope s = −n_u/n_w and sqrt(1 + s²) = 1/|n_w|, so asinh(s) = log((1 + n_u)/|n_w|), written
  // as log(|n_w|/(1 − n_u)) for n_u < 0 to avoid the cancellation in 1 + n_u.
  const double down = -n_w;
  const double ratio = n_u >= 0 ? (1 + n_u) / down : down / (1 - n_u);
  // cosh(asinh s) − 1 = s²/(sqrt(1 + s²) + 1) = n_u²/(|n_w|(1 + |n_w|)).
  return Eigen::Vector2d(b_ + a_ * std::log(ratio),
                         z_vertex_ + a_ * n_u * n_u / (down * (1 + down)));
}

Eigen::Vector3d Catenary::PointAt(double u_m) const {
  Eigen::Vector3d p = p1_ + u_m * e_u_;
  p.z() = vertical_ ? z_vertex_ : HeightAt(u_m);
  return p;
}

Eigen::Vector3d Catenary::LowestPoint() const {
  if (vertical_) {
    Eigen::Vector3d p = p1_;
    p.z() = z_vertex_;
    return p;
  }
  if (b_ >= 0 && b_ <= span_) {
    Eigen::Vector3d p = p1_ + b_ * e_u_;
    p.z() = z_vertex_;
    return p;
  }
  return p1_.z() <= p2_.z() ? p1_ : p2_;
}

double Catenary::ArcLength(double u0_m, double u1_m) const {
  if (vertical_) return u0_m <= 0 && u1_m >= span_ ? length_ : 0;
  return 2 * a_ * std::cosh((u0_m + u1_m - 2 * b_) / (2 * a_)) *
         std::sinh((u1_m - u0_m) / (2 * a_));
}

double Catenary::Sag() const {
  if (vertical_) {
    if (span_ > 0) return NearVerticalSag(span_, p2_.z() - p1_.z(), length_);
    // The limit dh → 0: the chord is farthest above the rope beside the upper mount, where the
    // rope is at its lowest; so the sag is that point's depth below the upper mount.
    return std::max(p1_.z(), p2_.z()) - z_vertex_;
  }
  const double chord_slope = (p2_.z() - p1_.z()) / span_;
  const double u = std::clamp(UWithSlope(chord_slope), 0.0, span_);
  return p1_.z() + chord_slope * u - HeightAt(u);
}

Eigen::Vector3d Catenary::PointAtArcLength(double s_m) const {
  const double s = std::clamp(s_m, 0.0, length_);
  if (s == 0) return p1_;
  if (s == length_) return p2_;
  if (vertical_) {
    const double drop1 = p1_.z() - z_vertex_;
    Eigen::Vector3d p = s <= drop1 ? p1_ : p2_;
    p.z() = s <= drop1 ? p1_.z() - s : z_vertex_ + (s - drop1);
    return p;
  }
  // s(u) = a·(sinh((u − b)/a) + sinh(b/a)), inverted.
  double u = b_ + a_ * std::asinh(s / a_ - std::sinh(b_ / a_));
  // b + a·asinh(…) cancels when |b| ≫ dh (nearly taut ropes); one Newton step on the
  // cancellation-free ArcLength restores full precision.
  u += (s - ArcLength(0, u)) / std::cosh((u - b_) / a_);
  return PointAt(u);
}

std::vector<Eigen::Vector3d> Catenary::Sample(int n) const {
  if (n < 2)
    throw std::invalid_argument("catenary: at least 2 samples are needed, got " +
                                std::to_string(n));
  std::vector<Eigen::Vector3d> points(n);
  for (int i = 0; i < n; ++i) points[i] = PointAtArcLength(length_ * i / (n - 1));
  return points;
}

}  // namespace tetherplan
