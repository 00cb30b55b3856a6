// The BRDF Explorer export: the tables it emits reproduce the model (read back from the text,
// interpolated as the shader does, compared with FittedBrdf's own tables and profiles), and
// its GLSL compiles with glslangValidator as a complete fragment shader, and loaded by BRDF
// Explorer's own reading rules it compiles in the form of its shader templates.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "export/brdf_explorer_writer.h"
#include "export/fit_export.h"
#include "brdf_explorer_fixtures.h"
#include "math/errors.h"
#include "model/fitted_brdf.h"

using namespace brdfmap;

namespace {

/// The emitted constants, read back: `const float NAME = V;`, `const int NAME = N;` and
/// `const float NAME[N] = float[N](...);`.
struct Emitted {
  std::map<std::string, double> scalars;
  std::map<std::string, std::vector<double>> arrays;

  explicit Emitted(const std::string& shader) {
    std::size_t at = 0;
    while ((at = shader.find("const ", at)) != std::string::npos) {
      const std::size_t name_start = shader.find(' ', at + 6) + 1;
      const std::size_t name_end = shader.find_first_of(" [", name_start);
      const std::string name = shader.substr(name_start, name_end - name_start);
      const std::size_t end = shader.find(';', name_end);
      if (shader[name_end] == '[') {
        const std::size_t open = shader.find('(', name_end);
        std::stringstream list(shader.substr(open + 1, end - open - 2));
        std::vector<double> values;
        std::string item;
        while (std::getline(list, item, ',')) values.push_back(std::stod(item));
        const std::size_t declared = std::stoul(shader.substr(name_end + 1));
        REQUIRE(values.size() == declared);
        arrays[name] = values;
      } else {
        const std::size_t equals = shader.find('=', name_end);
        const std::string value = shader.substr(equals + 1, end - equals - 1);
        if (value.find("vec3") == std::string::npos) scalars[name] = std::stod(value);
      }
      at = end;
    }
  }
  double scalar(const std::string& name) const {
    INFO(name);
    REQUIRE(scalars.count(name) == 1);
    return scalars.at(name);
  }
  const std::vector<double>& array(const std::string& name) const {
    INFO(name);
    REQUIRE(arrays.count(name) == 1);
    return arrays.at(name);
  }
  /// The shader's linear table lookup NAME(x), from the emitted grid constants.
  double lookup(const std::string& name, double x) const {
    const std::vector<double>& t = array(name + "_table");
    if (scalars.count(name + "_period")) x = wrap_angle(x, scalar(name + "_period"));
    const double u = (x - scalar(name + "_lo")) / scalar(name + "_step");
    if (!(u >= 0.0) || u > static_cast<double>(t.size() - 1)) return 0.0;
    const std::size_t i = std::min(static_cast<std::size_t>(u), t.size() - 2);
    const double w = u - static_cast<double>(i);
    return t[i] * (1.0 - w) + t[i + 1] * w;
  }
  /// The shader's g(k): the closed form from its emitted T table, or the bilinear
  /// interpolation of the emitted node values.
  double g(const std::string& lobe, const Vec3& k) const {
    if (scalars.count(lobe + "_g_tail_scale")) return closed_form_g(lobe, k);
    const int nt = static_cast<int>(scalar(lobe + "_g_theta_count"));
    const int np = static_cast<int>(scalar(lobe + "_g_phi_count"));
    const std::vector<double>& t = array(lobe + "_g_table");
    REQUIRE(t.size() == static_cast<std::size_t>(nt * np));
    auto node = [&](int i) {
      const double x = 1.0 - static_cast<double>(i) / (nt - 1);
      return kHalfPi * (1.0 - x * x);
    };
    const double theta = std::clamp(std::atan2(std::hypot(k.x, k.y), k.z), 0.0, kHalfPi);
    const int i0 = std::clamp(static_cast<int>((1.0 - std::sqrt(1.0 - theta / kHalfPi)) * (nt - 1)), 0, nt - 2);
    const double wt = std::clamp((theta - node(i0)) / (node(i0 + 1) - node(i0)), 0.0, 1.0);
    const double pj = wrap_angle(std::atan2(k.y, k.x)) / (kTwoPi / np);
    const int j0 = static_cast<int>(pj) % np, j1 = (j0 + 1) % np;
    const double wp = pj - std::floor(pj);
    auto at = [&](int i, int j) { return t[static_cast<std::size_t>(i * np + (np == 1 ? 0 : j))]; };
    const double a = at(i0, j0) * (1.0 - wp) + at(i0, j1) * wp;
    const double b = at(i0 + 1, j0) * (1.0 - wp) + at(i0 + 1, j1) * wp;
    return std::max(a * (1.0 - wt) + b * wt, scalar(lobe + "_g_floor"));
  }
  double closed_form_g(const std::string& lobe, const Vec3& k) const;
};

/// The closed-form g of model/shadowing_table.h, written out again from its emitted constants.
double Emitted::closed_form_g(const std::string& lobe, const Vec3& k) const {
  const std::vector<double>& tail = array(lobe + "_g_tail");
  const std::vector<double>& slope = array(lobe + "_g_tail_slope");
  REQUIRE(tail.size() == slope.size());
  const double c = scalar(lobe + "_g_cos_phi0"), s = scalar(lobe + "_g_sin_phi0");
  const double kx = k.x * c + k.y * s, ky = k.y * c - k.x * s;
  const double along = std::hypot(scalar(lobe + "_g_alpha_x") * kx, scalar(lobe + "_g_alpha_y") * ky);
  const double kz = std::max(k.z, 0.0);
  const double scaled_z = scalar(lobe + "_g_root_beta") * kz;
  const double u = scaled_z / (along + scaled_z) * static_cast<double>(tail.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(u), tail.size() - 2);
  const double w = u - static_cast<double>(i);
  const double tau = i + 2 == tail.size()
                         ? tail[i] * (1.0 - w)
                         : (2 * w * w * w - 3 * w * w + 1) * tail[i] + (w * w * w - 2 * w * w + w) * slope[i] +
                               (3 * w * w - 2 * w * w * w) * tail[i + 1] + (w * w * w - w * w) * slope[i + 1];
  return std::max((scalar(lobe + "_mean_cosine") * kz + along * scalar(lobe + "_g_tail_scale") * tau) / k.length(),
                  scalar(lobe + "_g_floor"));
}

Vec3 random_direction(std::mt19937& rng, double theta_max) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  return direction_from_spherical(theta_max * unit(rng), kTwoPi * unit(rng));
}

double relative(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-30); }

/// A command's exit status and its output (stdout and stderr).
int run(const std::string& command, std::string& output) {
  output.clear();
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  char buffer[4096];
  std::size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) output.append(buffer, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// The .brdf's GLSL as a complete fragment shader: the parameters as uniforms, BRDF called in
/// main() with directions that depend on the fragment (so nothing folds away).
std::string fragment_shader(const std::string& document) {
  std::string uniforms;
  const auto begin = document.find("::begin parameters\n"), end = document.find("::end parameters");
  REQUIRE(begin != std::string::npos);
  REQUIRE(end != std::string::npos);
  std::istringstream lines(document.substr(begin + 19, end - begin - 19));
  std::string type, name, rest;
  while (lines >> type >> name) {
    std::getline(lines, rest);
    uniforms += "uniform " + std::string(type == "color" ? "vec3" : type) + " " + name + ";\n";
  }
  return "#version 330\n" + uniforms + "out vec4 brdfmap_colour;\n" + brdf_explorer_shader(document) +
         R"(
void main() {
  vec3 N = vec3(0.0, 0.0, 1.0), X = vec3(1.0, 0.0, 0.0), Y = vec3(0.0, 1.0, 0.0);
  vec2 uv = gl_FragCoord.xy / 512.0 - 0.5;
  vec3 L = normalize(vec3(uv, 1.0));
  vec3 V = normalize(vec3(-0.3, 0.2, 0.9));
  brdfmap_colour = vec4(BRDF(L, V, N, X, Y) + BRDF(V, vec3(uv.y, uv.x, 0.5), N, X, Y), 1.0);
}
)";
}

std::string validator() {
  std::string output;
  const int status = run("command -v glslangValidator", output);
  if (status != 0) {
    FAIL("glslangValidator is not installed: the BRDF Explorer compile check needs it "
         "(Debian package glslang-tools; .ci/install-deps --test installs it)");
  }
  return "glslangValidator";
}

std::filesystem::path scratch_dir() {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("brdfmap-glsl-" + std::to_string(static_cast<long>(::getpid())));
  std::filesystem::create_directories(dir);
  return dir;
}

/// A .brdf document as BRDF Explorer reads it (BRDFBase::loadBRDF and BRDFAnalytic in
/// wdas/brdf): the first line names the type (analytic); every line whose trimmed text is
/// empty or starts with '#' is skipped, inside sections too (a '#define' in the shader would
/// vanish); sections open with ::begin NAME and close with ::end NAME, not nested; a
/// parameter line is `float NAME MIN MAX DEFAULT`, `bool NAME DEFAULT` or `color NAME R G B`,
/// anything else fails the load; shader lines are kept as written. The uniforms are what
/// BRDFBase::loadShaderFromFile puts where a template says ::INSERT_UNIFORMS_HERE:: (floats,
/// then bools, then colours).
struct BrdfExplorerLoad {
  bool loaded = false;
  std::string failure;
  std::string uniforms;
  std::string shader;
};

BrdfExplorerLoad load_as_brdf_explorer(const std::string& document) {
  BrdfExplorerLoad out;
  std::istringstream lines(document);
  std::string line;
  const auto trimmed = [](const std::string& text) {
    const auto first = text.find_first_not_of(" \t\r");
    if (first == std::string::npos) return std::string();
    return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
  };
  if (!std::getline(lines, line) || trimmed(line).substr(0, trimmed(line).find(' ')) != "analytic") {
    out.failure = "the first line is not 'analytic'";
    return out;
  }
  std::string section, floats, bools, colours;
  while (std::getline(lines, line)) {
    const std::string text = trimmed(line);
    if (text.empty() || text[0] == '#') continue;
    std::istringstream words(text);
    std::string token, name;
    words >> token;
    if (token == "::begin") {
      if (!section.empty()) {
        out.failure = "a section inside " + section;
        return out;
      }
      words >> section;
    } else if (token == "::end") {
      words >> name;
      if (name != section) {
        out.failure = "::end " + name + " closes " + section;
        return out;
      }
      section.clear();
    } else if (section == "parameters") {
      words >> name;
      if (token == "float") {
        floats += "uniform float " + name + ";\n";
      } else if (token == "bool") {
        bools += "uniform bool " + name + ";\n";
      } else if (token == "color") {
        colours += "uniform vec3 " + name + ";\n";
      } else {
        out.failure = "parameter line '" + text + "'";
        return out;
      }
    } else if (section == "shader") {
      out.shader += line + "\n";
    }
  }
  out.loaded = true;
  out.uniforms = floats + bools + colours;
  return out;
}

/// The global names BRDF Explorer's shader templates (src/shaderTemplates, wdas/brdf) declare
/// around the inserted BRDF: a shader defining any of them would not compile inside them.
/// Declared here as floats, so that a clash of any kind is an error.
const char* const kTemplateNames[] = {
    "PI_", "RGB2L", "BlinnPDF", "BlinnSample", "CosinePDF", "CosineSample", "MISPowerHeuristic",
    "PolarPDF", "PolarSample", "Sqr", "UniformPDF", "UniformSample", "fInvSamples", "fSamples",
    "hammersleySample", "lightDistanceFromCenter", "modifyLog", "rand", "warpSample1D",
    "texCoord", "eyeSpaceBitangent", "eyeSpaceNormal", "eyeSpaceTangent", "worldSpaceVert",
    "v_albedoData", "brightness", "exposure", "gamma", "incidentPhi", "incidentTheta", "phiD",
    "phiV", "renderWithIBL", "sampleMultOn", "showChroma", "thetaD", "thetaH",
    "useBRDFImportance", "useIBLImportance", "useLogPlot", "useMIS", "useThetaHSquared",
    "nSamples", "passNumber", "samplingMode", "stepSize", "totalSamples", "envRotMatrix",
    "envRotMatrixInverse", "modelViewMatrix", "projectionMatrix", "marginalProbTex", "probTex",
    "envCube", "texDims", "colorMask", "vectorToUV", "warpSample", "computeWithAreaLight",
    "computeWithDirectionalLight", "computeWithPointLight", "esNormal", "esTangent",
    "esBitangent", "tsSampleDir", "tsViewVec", "rotate", "rotate_vector", "uvToVector",
    "computeIBL", "envMapSample", "sampleBRDF"};

/// The loaded BRDF in the shape of BRDF Explorer's templates (#version 410, the template's
/// globals, the uniforms, the BRDF, a main that calls it as they do): the sphere's fragment
/// shader (`fragment`) or the 3-D plot's vertex shader.
std::string as_template_stage(const BrdfExplorerLoad& load, bool fragment) {
  std::string globals = "uniform vec3 incidentVector;\nuniform float useNDotL;\n";
  for (const char* name : kTemplateNames) globals += std::string("uniform float ") + name + ";\n";
  const std::string call =
      "  vec3 N = vec3(0.0, 0.0, 1.0), X = vec3(1.0, 0.0, 0.0), Y = vec3(0.0, 1.0, 0.0);\n"
      "  vec3 b = max(BRDF(normalize(incidentVector), normalize(direction), N, X, Y), vec3(0.0));\n"
      "  if (useNDotL != 0.0) b *= dot(N, normalize(incidentVector));\n";
  if (fragment) {
    return "#version 410\n" + globals + "in vec4 eyeSpaceVert;\nout vec4 fragColor;\n" +
           load.uniforms + "\n" + load.shader + "\nvoid main() {\n  vec3 direction = eyeSpaceVert.xyz;\n" +
           call + "  fragColor = vec4(b, 1.0);\n}\n";
  }
  return "#version 410\n" + globals + "in vec3 vtx_position;\nout vec4 eyeSpaceVert;\n" + load.uniforms +
         "\n" + load.shader + "\nvoid main() {\n  vec3 direction = vtx_position;\n" + call +
         "  eyeSpaceVert = vec4(normalize(vtx_position) * dot(b, vec3(1.0)), 1.0);\n"
         "  gl_Position = eyeSpaceVert;\n}\n";
}

}  // namespace

TEST_CASE("the BRDF Explorer document has the format's blocks and the fitted constants",
          "[export][brdf-explorer]") {
  const FitParameters parameters = test::brdf_explorer_fits()[0].parameters;
  const FittedBrdf brdf(parameters);
  const ExportOutput out = export_fit(brdf, ExportTarget::brdf_explorer, "fit.json");
  CHECK(out.extension == ".brdf");
  CHECK(parse_export_target("brdf-explorer") == ExportTarget::brdf_explorer);
  REQUIRE(out.bytes.rfind("analytic\n", 0) == 0);
  const auto parameters_begin = out.bytes.find("\n::begin parameters\n");
  const auto parameters_end = out.bytes.find("\n::end parameters\n");
  const auto shader_begin = out.bytes.find("\n::begin shader\n");
  const auto shader_end = out.bytes.find("\n::end shader\n");
  REQUIRE(parameters_begin != std::string::npos);
  REQUIRE(parameters_begin < parameters_end);
  REQUIRE(parameters_end < shader_begin);
  REQUIRE(shader_begin < shader_end);
  const std::string shader = brdf_explorer_shader(out.bytes);
  CHECK(shader.find("vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)") != std::string::npos);
  const std::string rho_d = "const vec3 brdfmap_rho_d = vec3(0.2, 0.15, 0.1);";
  CHECK(shader.find(rho_d) != std::string::npos);
  CHECK(shader.find("const vec3 brdfmap_fresnel_r0 = vec3(0.9, 0.6, 0.5);") != std::string::npos);
  const Emitted emitted(shader);
  CHECK(relative(emitted.scalar("brdfmap_lobe0_mean_cosine"), brdf.shadowing(0).mean_cosine()) < 1e-8);
  CHECK(brdf_explorer_shader("analytic\n") == "");
  BrdfExplorerOptions bad;
  bad.mixture_nodes = 1;
  CHECK_THROWS_AS(brdf_explorer_document(brdf, "fit.json", bad), InvalidArgument);
}

TEST_CASE("the emitted shadowing tables reproduce the model's g", "[export][brdf-explorer]") {
  std::mt19937 rng(7);
  for (const test::NamedFit& fit : test::brdf_explorer_fits()) {
    INFO(fit.name);
    const FittedBrdf brdf(fit.parameters);
    const Emitted emitted(brdf_explorer_shader(brdf_explorer_document(brdf, fit.name)));
    for (int lobe = 0; lobe < brdf.lobe_count(); ++lobe) {
      const std::string tag = "brdfmap_lobe" + std::to_string(lobe);
      CHECK(relative(emitted.scalar(tag + "_mean_cosine"), brdf.shadowing(lobe).mean_cosine()) < 1e-8);
      if (brdf.shadowing(lobe).closed_form()) {
        CHECK(emitted.array(tag + "_g_tail").size() == brdf.shadowing(lobe).tail().size());
      } else {
        CHECK(emitted.scalar(tag + "_g_phi_count") == (brdf.density(lobe).isotropic() ? 1 : 48));
      }
      double worst = 0.0;
      for (int n = 0; n < 2000; ++n) {
        // Near the horizon too, where the nodes are densest.
        const Vec3 k = random_direction(rng, n % 2 ? kHalfPi : 0.999 * kHalfPi);
        worst = std::max(worst, relative(emitted.g(tag, k), brdf.shadowing(lobe).g(k)));
      }
      // Only the 9 printed digits separate the two.
      CHECK(worst < 1e-7);
    }
  }
}

TEST_CASE("the emitted mixture tables reproduce the model's profiles", "[export][brdf-explorer]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const test::NamedFit& fit : test::brdf_explorer_fits()) {
    INFO(fit.name);
    const FittedBrdf brdf(fit.parameters);
    const Emitted emitted(brdf_explorer_shader(brdf_explorer_document(brdf, fit.name)));
    for (int lobe = 0; lobe < brdf.lobe_count(); ++lobe) {
      const MicrofacetDensity& density = brdf.density(lobe);
      const DensityParameters& p = density.parameters();
      const std::string tag = "brdfmap_lobe" + std::to_string(lobe);
      if (p.form == DensityForm::elliptical && p.profile == ProfileShape::student_t) {
        // A formula, no table.
        CHECK(emitted.arrays.count(tag + "_u_table") == 0);
        continue;
      }
      struct Axis {
        std::string name;
        const ConstrainedGmm* mixture;
        double lo, hi;
      };
      std::vector<Axis> axes;
      switch (p.form) {
        case DensityForm::elliptical: axes = {{"_u", &density.u(), 0.0, 1.0}}; break;
        case DensityForm::separable:
          axes = {{"_u", &density.u(), 0.0, kHalfPi}, {"_v", &density.v(), 0.0, kTwoPi}};
          break;
        case DensityForm::projected_disk:
          axes = {{"_u", &density.u(), -1.0, 1.0}, {"_v", &density.v(), -1.0, 1.0}};
          break;
        case DensityForm::slope_space:
          axes = {{"_u", &density.u(), -2.0, 2.0}, {"_v", &density.v(), -2.0, 2.0}};
          break;
      }
      for (const Axis& axis : axes) {
        INFO(axis.name);
        double peak = 0.0, worst = 0.0;
        for (int n = 0; n <= 4000; ++n) peak = std::max(peak, axis.mixture->density(axis.lo + (axis.hi - axis.lo) * n / 4000.0));
        REQUIRE(peak > 0.0);
        for (int n = 0; n < 4000; ++n) {
          const double x = axis.lo + (axis.hi - axis.lo) * unit(rng);
          worst = std::max(worst, std::abs(emitted.lookup(tag + axis.name, x) - axis.mixture->density(x)));
        }
        // Linear interpolation between 1024 nodes: the scale of MixtureLookup's own error.
        CHECK(worst < 2e-4 * peak);
        if (p.form == DensityForm::elliptical) {
          for (double zeta : {0.0, 0.3, 0.77, 0.99}) {
            CHECK(std::abs(emitted.lookup(tag + "_u", zeta) - density.profile(zeta)) < 2e-4 * peak);
          }
        }
      }
    }
  }
}

TEST_CASE("the BRDF Explorer GLSL compiles with glslangValidator", "[export][brdf-explorer][glsl]") {
  const std::string tool = validator();
  const auto dir = scratch_dir();
  std::string output;
  // The check can fail: a shader with an error is refused.
  {
    const auto broken = dir / "broken.frag";
    std::ofstream(broken) << "#version 330\nout vec4 c;\nvoid main() { c = vec3(1.0); }\n";
    CHECK(run(tool + " " + broken.string(), output) != 0);
  }
  for (const test::NamedFit& fit : test::brdf_explorer_fits()) {
    INFO(fit.name);
    const FittedBrdf brdf(fit.parameters);
    const auto path = dir / (fit.name + ".frag");
    std::ofstream(path) << fragment_shader(brdf_explorer_document(brdf, fit.name));
    // -l: also link the stage (every function the shader calls must be defined).
    const int status = run(tool + " -l " + path.string(), output);
    INFO(output);
    CHECK(status == 0);
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("the BRDF Explorer file loads by BRDF Explorer's rules and compiles in its templates' form",
          "[export][brdf-explorer][glsl]") {
  const std::string tool = validator();
  const auto dir = scratch_dir();
  std::string output;
  // The reading can fail: BRDF Explorer refuses a parameter type it does not know, and drops
  // a shader's '#' lines (the shader then lacks what they defined).
  CHECK_FALSE(load_as_brdf_explorer("analytic\n::begin parameters\nint n 1\n::end parameters\n").loaded);
  const BrdfExplorerLoad hashed = load_as_brdf_explorer(
      "analytic\n::begin shader\n#define K 2.0\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) "
      "{ return vec3(K); }\n::end shader\n");
  REQUIRE(hashed.loaded);
  {
    const auto path = dir / "hashed.frag";
    std::ofstream(path) << as_template_stage(hashed, true);
    CHECK(run(tool + " " + path.string(), output) != 0);
  }
  for (const test::NamedFit& fit : test::brdf_explorer_fits()) {
    INFO(fit.name);
    const BrdfExplorerLoad load = load_as_brdf_explorer(brdf_explorer_document(FittedBrdf(fit.parameters), fit.name));
    INFO(load.failure);
    REQUIRE(load.loaded);
    for (const bool fragment : {true, false}) {
      // The sphere's fragment shader and the 3-D plot's vertex shader: the BRDF must compile in
      // both stages (no fragment-only built-ins).
      const auto path = dir / (fit.name + (fragment ? ".frag" : ".vert"));
      std::ofstream(path) << as_template_stage(load, fragment);
      const int status = run(tool + " " + path.string(), output);
      INFO(output);
      CHECK(status == 0);
    }
  }
  std::filesystem::remove_all(dir);
}
