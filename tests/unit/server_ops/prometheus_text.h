#pragma once
// A small parser of the Prometheus text exposition format 0.0.4, strict enough to catch what
// a scraper would reject: every sample belongs to a family announced by # HELP and # TYPE,
// names and label names are valid, label values are quoted, values are numbers.

#include <cstdlib>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace tessera::server::testing {

struct PromSample {
    std::string name;
    std::map<std::string, std::string> labels;
    double value = 0;
};

struct PromFamily {
    std::string help, type;
    std::vector<PromSample> samples;
};

struct PromText {
    std::map<std::string, PromFamily> families;
    std::vector<std::string> errors; ///< empty when the text parsed

    /// The value of `name` with exactly `labels`; NaN-free -1 when absent.
    double value(const std::string& family, const std::string& name,
                 const std::map<std::string, std::string>& labels = {}) const {
        auto it = families.find(family);
        if (it == families.end()) return -1;
        for (const PromSample& s : it->second.samples)
            if (s.name == name && s.labels == labels) return s.value;
        return -1;
    }
};

/// The family a sample name belongs to (histograms add _bucket, _sum, _count).
inline std::string familyOf(const std::string& name, const std::map<std::string, PromFamily>& f) {
    if (f.count(name)) return name;
    for (const char* suffix : {"_bucket", "_sum", "_count"}) {
        const std::string s(suffix);
        if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) {
            const std::string base = name.substr(0, name.size() - s.size());
            if (f.count(base) && f.at(base).type == "histogram") return base;
        }
    }
    return {};
}

inline bool parseLabels(const std::string& text, std::map<std::string, std::string>& out) {
    static const std::regex label(R"(\s*([a-zA-Z_][a-zA-Z0-9_]*)=\"((?:[^\"\\]|\\.)*)\"\s*,?)");
    auto begin = std::sregex_iterator(text.begin(), text.end(), label);
    size_t consumed = 0;
    for (auto it = begin; it != std::sregex_iterator(); ++it) {
        if (size_t(it->position()) != consumed) return false;
        out[(*it)[1]] = (*it)[2];
        consumed += it->length();
    }
    return consumed == text.size();
}

inline PromText parsePromText(const std::string& text) {
    static const std::regex help(R"(# HELP ([a-zA-Z_:][a-zA-Z0-9_:]*) (.*))");
    static const std::regex type(
        R"(# TYPE ([a-zA-Z_:][a-zA-Z0-9_:]*) (counter|gauge|histogram|summary|untyped))");
    static const std::regex sample(R"(([a-zA-Z_:][a-zA-Z0-9_:]*)(\{(.*)\})? ([^ ]+)( -?[0-9]+)?)");
    PromText out;
    std::istringstream lines(text);
    std::string line;
    std::smatch m;
    while (std::getline(lines, line)) {
        if (line.empty()) continue;
        if (std::regex_match(line, m, help)) {
            out.families[m[1]].help = m[2];
        } else if (std::regex_match(line, m, type)) {
            out.families[m[1]].type = m[2];
        } else if (std::regex_match(line, m, sample)) {
            PromSample s{m[1], {}, 0};
            if (m[3].matched && !parseLabels(m[3], s.labels))
                out.errors.push_back("labels: " + line);
            const std::string v = m[4];
            char* end = nullptr;
            s.value = std::strtod(v.c_str(), &end);
            if (v != "+Inf" && v != "-Inf" && v != "NaN" && *end != '\0')
                out.errors.push_back("value: " + line);
            const std::string family = familyOf(s.name, out.families);
            if (family.empty())
                out.errors.push_back("no # TYPE for: " + line);
            else
                out.families[family].samples.push_back(std::move(s));
        } else if (line[0] != '#') {
            out.errors.push_back("unparsable: " + line);
        }
    }
    for (const auto& [name, family] : out.families)
        if (family.type.empty() || family.help.empty())
            out.errors.push_back("family without HELP/TYPE: " + name);
    return out;
}

} // namespace tessera::server::testing
