#include "urdf.hpp"

#include <tinyxml2.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

namespace exo::rnea {
namespace {

using tinyxml2::XMLElement;

// Locates elements and attributes in the source text for file:line:col messages.
class Source {
 public:
  Source(std::string text, std::string origin) : text_(std::move(text)), origin_(std::move(origin)) {
    std::istringstream in(text_);
    for (std::string line; std::getline(in, line);) lines_.push_back(line);
  }
  const std::string& text() const { return text_; }
  [[noreturn]] void fail(int line, int col, const std::string& msg) const {
    throw UrdfError(origin_ + ":" + std::to_string(line) + ":" + std::to_string(col) + ": " + msg);
  }
  [[noreturn]] void fail(const XMLElement* e, const std::string& msg, const char* attr = nullptr) const {
    const int line = e ? e->GetLineNum() : 1;
    fail(line, column(line, e ? e->Name() : nullptr, attr), msg);
  }

 private:
  int column(int line, const char* element, const char* attr) const {
    if (line < 1 || line > static_cast<int>(lines_.size())) return 1;
    const std::string& l = lines_[line - 1];
    size_t pos = std::string::npos;
    if (attr) pos = l.find(std::string(attr) + "=");
    if (pos == std::string::npos && element) pos = l.find(std::string("<") + element);
    return pos == std::string::npos ? 1 : static_cast<int>(pos) + 1;
  }
  std::string text_, origin_;
  std::vector<std::string> lines_;
};

const char* required(const Source& src, const XMLElement* e, const char* attr) {
  const char* v = e->Attribute(attr);
  if (!v) src.fail(e, std::string("<") + e->Name() + "> needs attribute '" + attr + "'");
  return v;
}

std::vector<double> numbers(const Source& src, const XMLElement* e, const char* attr, size_t count,
                            const char* fallback) {
  const char* text = e ? e->Attribute(attr) : nullptr;
  if (!text) text = fallback;
  if (!text) src.fail(e, std::string("<") + e->Name() + "> needs attribute '" + attr + "'", attr);
  std::vector<double> out;
  const char* p = text;
  char* end = nullptr;
  while (true) {
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
    if (!*p) break;
    const double x = std::strtod(p, &end);
    if (end == p || !std::isfinite(x))
      src.fail(e, std::string("attribute '") + attr + "' holds '" + text + "': expected " +
                      std::to_string(count) + " finite number(s)", attr);
    out.push_back(x);
    p = end;
  }
  if (out.size() != count)
    src.fail(e, std::string("attribute '") + attr + "' holds '" + text + "': expected " +
                    std::to_string(count) + " numbers, got " + std::to_string(out.size()), attr);
  return out;
}

Eigen::Vector3d vec3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

// <origin xyz rpy/> (absent: identity).
void read_origin(const Source& src, const XMLElement* parent, Eigen::Matrix3d& R, Eigen::Vector3d& p) {
  const XMLElement* o = parent->FirstChildElement("origin");
  p = o ? vec3(numbers(src, o, "xyz", 3, "0 0 0")) : Eigen::Vector3d::Zero();
  R = o ? rpy_to_matrix(vec3(numbers(src, o, "rpy", 3, "0 0 0"))) : Eigen::Matrix3d::Identity();
}

Inertia read_inertial(const Source& src, const XMLElement* link) {
  Inertia b;
  const XMLElement* in = link->FirstChildElement("inertial");
  if (!in) return b;  // a massless link is allowed (URDF does)
  Eigen::Matrix3d R;
  read_origin(src, in, R, b.com_m);
  const XMLElement* mass = in->FirstChildElement("mass");
  if (!mass) src.fail(in, "<inertial> needs <mass value=...>");
  b.mass_kg = numbers(src, mass, "value", 1, nullptr)[0];
  if (b.mass_kg < 0) src.fail(mass, "mass must be >= 0", "value");
  const XMLElement* ie = in->FirstChildElement("inertia");
  if (!ie) src.fail(in, "<inertial> needs <inertia ixx=... izz=...>");
  auto get = [&](const char* name) { return numbers(src, ie, name, 1, "0")[0]; };
  Eigen::Matrix3d I;
  I << get("ixx"), get("ixy"), get("ixz"), get("ixy"), get("iyy"), get("iyz"), get("ixz"), get("iyz"), get("izz");
  b.about_com_kg_m2 = R * I * R.transpose();
  return b;
}

struct RawJoint {
  const XMLElement* element;
  std::string parent, child;
};

Model parse(const Source& src) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(src.text().c_str(), src.text().size()) != tinyxml2::XML_SUCCESS)
    src.fail(doc.ErrorLineNum(), 1, std::string("XML: ") + doc.ErrorStr());
  const XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) src.fail(doc.RootElement(), "the root element must be <robot>");
  std::map<std::string, const XMLElement*> links;
  for (const XMLElement* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    const std::string name = required(src, l, "name");
    if (!links.emplace(name, l).second) src.fail(l, "link '" + name + "' defined twice", "name");
  }
  if (links.empty()) src.fail(robot, "no <link> in <robot>");
  std::map<std::string, RawJoint> by_parent;
  std::set<std::string> children;
  for (const XMLElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    required(src, j, "name");
    const XMLElement* pe = j->FirstChildElement("parent");
    const XMLElement* ce = j->FirstChildElement("child");
    if (!pe || !ce) src.fail(j, "<joint> needs <parent link=...> and <child link=...>");
    RawJoint rj{j, required(src, pe, "link"), required(src, ce, "link")};
    if (!links.count(rj.parent)) src.fail(pe, "unknown link '" + rj.parent + "'", "link");
    if (!links.count(rj.child)) src.fail(ce, "unknown link '" + rj.child + "'", "link");
    if (!children.insert(rj.child).second) src.fail(ce, "link '" + rj.child + "' has two parents", "link");
    if (by_parent.count(rj.parent))
      src.fail(j, "link '" + rj.parent + "' has two child joints: only serial chains are supported");
    by_parent.emplace(rj.parent, rj);
  }
  std::vector<std::string> roots;
  for (const auto& [name, e] : links)
    if (!children.count(name)) roots.push_back(name);
  if (roots.size() != 1)
    src.fail(robot, "expected one root link, found " + std::to_string(roots.size()) +
                        (roots.empty() ? " (the joints form a loop)" : ""));
  std::vector<JointSpec> specs;
  std::string at = roots[0];
  while (by_parent.count(at)) {
    const RawJoint& rj = by_parent.at(at);
    const XMLElement* j = rj.element;
    JointSpec s;
    s.name = j->Attribute("name");
    const std::string type = required(src, j, "type");
    if (type == "revolute" || type == "continuous")
      s.type = JointType::Revolute;
    else if (type == "prismatic")
      s.type = JointType::Prismatic;
    else if (type == "fixed")
      s.type = JointType::Fixed;
    else
      src.fail(j, "joint type '" + type + "' is not supported (revolute, continuous, prismatic, fixed)", "type");
    read_origin(src, j, s.R, s.p);
    const XMLElement* ax = j->FirstChildElement("axis");
    const Eigen::Vector3d axis = vec3(numbers(src, ax, "xyz", 3, "1 0 0"));
    if (s.type != JointType::Fixed && axis.norm() < 1e-12)
      src.fail(ax ? ax : j, "joint axis is zero", "xyz");
    s.axis = s.type == JointType::Fixed ? Eigen::Vector3d::UnitX() : Eigen::Vector3d(axis.normalized());
    s.link = rj.child;
    s.body = read_inertial(src, links.at(rj.child));
    specs.push_back(s);
    at = rj.child;
  }
  if (specs.size() + 1 != links.size())
    src.fail(robot, "some links are not connected to the chain from '" + roots[0] + "'");
  try {
    return Model(specs, roots[0]);
  } catch (const ModelError& e) {
    src.fail(robot, e.what());
  }
}

std::string fmt3(const Eigen::Vector3d& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g", v.x(), v.y(), v.z());
  return buf;
}
std::string fmt1(double x) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

}  // namespace

Eigen::Matrix3d rpy_to_matrix(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d matrix_to_rpy(const Eigen::Matrix3d& R) {
  const double sp = std::max(-1.0, std::min(1.0, -R(2, 0)));
  const double pitch = std::asin(sp);
  if (std::fabs(sp) > 1.0 - 1e-12)  // gimbal lock: roll folded into yaw
    return {0.0, pitch, std::atan2(-R(0, 1), R(1, 1))};
  return {std::atan2(R(2, 1), R(2, 2)), std::atan2(-R(2, 0), std::hypot(R(2, 1), R(2, 2))),
          std::atan2(R(1, 0), R(0, 0))};
}

Model load_urdf_string(const std::string& xml, const std::string& origin) {
  return parse(Source(xml, origin));
}

Model load_urdf_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UrdfError(path + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return parse(Source(text.str(), path));
}

void write_urdf(const Model& model, std::ostream& out, const std::string& robot_name) {
  out << "<?xml version=\"1.0\"?>\n<robot name=\"" << robot_name << "\">\n";
  out << "  <link name=\"" << model.base_link() << "\"/>\n";
  std::string parent = model.base_link();
  int index = 0;
  for (const JointSpec& s : model.specs()) {
    const std::string link = s.link.empty() ? "link" + std::to_string(index) : s.link;
    const Inertia& b = s.body;
    const Eigen::Matrix3d& I = b.about_com_kg_m2;
    out << "  <link name=\"" << link << "\">\n    <inertial>\n"
        << "      <origin xyz=\"" << fmt3(b.com_m) << "\" rpy=\"0 0 0\"/>\n"
        << "      <mass value=\"" << fmt1(b.mass_kg) << "\"/>\n"
        << "      <inertia ixx=\"" << fmt1(I(0, 0)) << "\" ixy=\"" << fmt1(I(0, 1)) << "\" ixz=\""
        << fmt1(I(0, 2)) << "\" iyy=\"" << fmt1(I(1, 1)) << "\" iyz=\"" << fmt1(I(1, 2))
        << "\" izz=\"" << fmt1(I(2, 2)) << "\"/>\n    </inertial>\n  </link>\n";
    const char* type = s.type == JointType::Revolute ? "revolute"
                       : s.type == JointType::Prismatic ? "prismatic" : "fixed";
    out << "  <joint name=\"" << s.name << "\" type=\"" << type << "\">\n"
        << "    <parent link=\"" << parent << "\"/>\n    <child link=\"" << link << "\"/>\n"
        << "    <origin xyz=\"" << fmt3(s.p) << "\" rpy=\"" << fmt3(matrix_to_rpy(s.R)) << "\"/>\n";
    if (s.type != JointType::Fixed) out << "    <axis xyz=\"" << fmt3(s.axis) << "\"/>\n";
    if (s.type != JointType::Fixed)  // the model has no limits: write wide ones
      out << "    <limit lower=\"-1e9\" upper=\"1e9\" effort=\"1e9\" velocity=\"1e9\"/>\n";
    out << "  </joint>\n";
    parent = link;
    ++index;
  }
  out << "</robot>\n";
}

void write_urdf_file(const Model& model, const std::string& path, const std::string& robot_name) {
  std::ofstream out(path);
  if (!out) throw UrdfError(path + ": cannot write");
  write_urdf(model, out, robot_name);
  if (!out) throw UrdfError(path + ": write failed");
}

}  // namespace exo::rnea
