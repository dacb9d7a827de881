// Profile files: the TOML schema of docs/profiles.md read with toml++ into ProfileFile, and
// written back (profile_file.h).
#include "formats/profile_file.h"

#include <algorithm>
#include <utility>

#include "formats/toml_node.h"
#include "formats/toml_text.h"

namespace mocapforge::formats {
namespace {

ProfileName NameAt(std::string text, const toml::source_region& where) {
  ProfileName n;
  n.name = std::move(text);
  n.line = where.begin.line;
  n.column = where.begin.column;
  return n;
}

class FileParser {
 public:
  explicit FileParser(std::string_view source) : source_(source) {}

  Status Top(const toml::table& root, ProfileFile* file) const {
    for (auto&& [key, node] : root) {
      const std::string_view k = key.str();
      if (k == "roles") {
        const auto* t = node.as_table();
        if (t == nullptr) return Expected(node, "a table", "[roles]");
        if (Status s = Roles(*t, file); !s.ok()) return s;
      } else if (k == "mirror") {
        const auto* t = node.as_table();
        if (t == nullptr) return Expected(node, "a table", "[mirror]");
        if (Status s = Mirror(*t, file); !s.ok()) return s;
      } else if (k == "coarse") {
        if (Status s = Coarse(node, file); !s.ok()) return s;
      } else if (k == "name" || k == "description") {
        if (!node.is_string()) return Expected(node, "a string", std::string(k));
      } else {
        return Error(key.source(), "unknown key '" + std::string(k) +
                                       "' (expected roles, mirror, coarse, name, description)");
      }
    }
    return Status::Ok();
  }

 private:
  Status Error(const toml::source_region& where, std::string_view message) const {
    return Status::At(ErrorKind::kConfig, source_, where.begin.line, where.begin.column, message);
  }
  Status Expected(const toml::node& node, std::string_view what, std::string_view context) const {
    return Error(node.source(), "expected " + std::string(what) + " for " + std::string(context) +
                                    ", found " + std::string(TomlTypeName(node)));
  }

  Status String(const toml::node& node, std::string_view context, ProfileName* out) const {
    const auto* s = node.as_string();
    if (s == nullptr) return Expected(node, "a joint name (a string)", context);
    if (s->get().empty())
      return Error(node.source(), "empty joint name for " + std::string(context));
    *out = NameAt(s->get(), node.source());
    return Status::Ok();
  }

  Status StringArray(const toml::node& node, std::string_view context,
                     std::vector<ProfileName>* out) const {
    const auto* arr = node.as_array();
    if (arr == nullptr) return Expected(node, "an array of joint names", context);
    for (const toml::node& el : *arr) {
      ProfileName name;
      if (Status s = String(el, context, &name); !s.ok()) return s;
      out->push_back(std::move(name));
    }
    return Status::Ok();
  }

  Status Roles(const toml::table& table, ProfileFile* file) const {
    for (auto&& [key, node] : table) {
      const auto* it = std::find(kProfileRoleKeys.begin(), kProfileRoleKeys.end(), key.str());
      if (it == kProfileRoleKeys.end()) {
        std::string known;
        for (std::string_view k : kProfileRoleKeys) {
          known += known.empty() ? "" : ", ";
          known += k;
        }
        return Error(key.source(), "unknown role '" + std::string(key.str()) +
                                       "' in [roles] (expected one of " + known + ")");
      }
      ProfileName name;
      if (Status s = String(node, "roles." + std::string(key.str()), &name); !s.ok()) return s;
      file->roles[static_cast<std::size_t>(it - kProfileRoleKeys.begin())] = std::move(name);
    }
    return Status::Ok();
  }

  Status Mirror(const toml::table& table, ProfileFile* file) const {
    file->has_mirror = true;
    file->mirror_table = NameAt("mirror", table.source());
    for (auto&& [key, node] : table) {
      if (key.str() != "pairs") {
        return Error(key.source(),
                     "unknown key '" + std::string(key.str()) + "' in [mirror] (expected pairs)");
      }
      const auto* pairs = node.as_array();
      if (pairs == nullptr) {
        return Expected(node, "an array of [left, right] joint-name pairs", "mirror.pairs");
      }
      for (const toml::node& el : *pairs) {
        const auto* pair = el.as_array();
        if (pair == nullptr || pair->size() != 2) {
          return Error(el.source(),
                       "expected a pair [\"LeftJoint\", \"RightJoint\"] in mirror.pairs");
        }
        std::array<ProfileName, 2> names;
        for (std::size_t i = 0; i < 2; ++i) {
          if (Status s = String(*pair->get(i), "mirror.pairs", &names[i]); !s.ok()) return s;
        }
        file->mirror_pairs.push_back(std::move(names));
      }
    }
    return Status::Ok();
  }

  // One [[coarse]] table.
  Status Group(const toml::table& table, ProfileFile::Group* group) const {
    bool has_name = false;
    for (auto&& [key, value] : table) {
      if (key.str() == "name") {
        const auto* s = value.as_string();
        if (s == nullptr) return Expected(value, "a string", "coarse.name");
        if (s->get().empty()) return Error(value.source(), "empty coarse group name");
        group->name = NameAt(s->get(), value.source());
        has_name = true;
      } else if (key.str() == "joints") {
        if (Status s = StringArray(value, "coarse.joints", &group->joints); !s.ok()) return s;
      } else if (key.str() == "subtrees") {
        if (Status s = StringArray(value, "coarse.subtrees", &group->subtrees); !s.ok()) return s;
      } else {
        return Error(key.source(), "unknown key '" + std::string(key.str()) +
                                       "' in [[coarse]] (expected name, joints, subtrees)");
      }
    }
    if (!has_name) return Error(table.source(), "[[coarse]] group without a name");
    if (group->joints.empty() && group->subtrees.empty()) {
      return Error(table.source(), "coarse group '" + group->name.name +
                                       "' lists no joints (give joints or subtrees)");
    }
    return Status::Ok();
  }

  Status Coarse(const toml::node& node, ProfileFile* file) const {
    const auto* groups = node.as_array();
    if (groups == nullptr) {
      return Expected(node, "an array of tables ([[coarse]])", "coarse");
    }
    file->has_coarse = true;
    for (const toml::node& el : *groups) {
      const auto* table = el.as_table();
      if (table == nullptr) return Expected(el, "a table ([[coarse]])", "coarse");
      ProfileFile::Group group;
      if (Status s = Group(*table, &group); !s.ok()) return s;
      for (const ProfileFile::Group& other : file->coarse) {
        if (other.name.name == group.name.name) {
          return Status::At(ErrorKind::kConfig, source_, group.name.line, group.name.column,
                            "coarse group '" + group.name.name +
                                "' is defined twice (first at line " +
                                std::to_string(other.name.line) + ")");
        }
      }
      file->coarse.push_back(std::move(group));
    }
    return Status::Ok();
  }

  std::string_view source_;
};

// ["a", "b"]
std::string NameArray(const std::vector<ProfileName>& names) {
  std::string out = "[";
  for (std::size_t i = 0; i < names.size(); ++i) {
    out += i == 0 ? "" : ", ";
    out += TomlString(names[i].name, ControlEscapes::kUnicode);
  }
  return out + "]";
}

}  // namespace

Status ParseProfileFile(std::string_view text, std::string_view source, ProfileFile* out) {
  *out = ProfileFile();
  out->source = std::string(source);
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    return Status::At(ErrorKind::kConfig, source, e.source().begin.line, e.source().begin.column,
                      "TOML syntax error: " + std::string(e.description()));
  }
  return FileParser(source).Top(root, out);
}

std::string ProfileFileToToml(const ProfileFile& file) {
  auto quoted = [](const ProfileName& n) { return TomlString(n.name, ControlEscapes::kUnicode); };
  std::string out;
  out += "# mocapforge skeleton profile (docs/profiles.md): joint names, not indices.\n";
  out += "[roles]\n";
  for (std::size_t r = 0; r < kProfileRoleCount; ++r) {
    if (!file.roles[r]) continue;
    out += kProfileRoleKeys[r];
    out += " = ";
    out += quoted(*file.roles[r]);
    out += '\n';
  }
  if (file.has_mirror) {
    out += "\n[mirror]\npairs = [\n";
    for (const auto& [a, b] : file.mirror_pairs) out += "  [" + quoted(a) + ", " + quoted(b) + "],\n";
    out += "]\n";
  }
  for (const ProfileFile::Group& group : file.coarse) {
    out += "\n[[coarse]]\nname = " + quoted(group.name);
    if (!group.joints.empty() || group.subtrees.empty()) out += "\njoints = " + NameArray(group.joints);
    if (!group.subtrees.empty()) out += "\nsubtrees = " + NameArray(group.subtrees);
    out += "\n";
  }
  return out;
}

}  // namespace mocapforge::formats
