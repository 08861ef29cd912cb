// libxml2 reading: the whole document into libxml2's tree (internal entities substituted under
// libxml2's own entity-amplification limits; external entities and DTDs never loaded, by the
// entity loader this file installs), then copied into our Document element by element with the
// limits checked, then freed.
#include "svg_parse.h"

#include <libxml/parser.h>
#include <libxml/tree.h>
#include <memory>
#include <mutex>
#include <string>
#include <zlib.h>

namespace tessera::import::svg {
namespace {

constexpr const char* kSvgNamespace = "http://www.w3.org/2000/svg";
constexpr const char* kXlinkNamespace = "http://www.w3.org/1999/xlink";

std::string text(const xmlChar* s) { return s ? reinterpret_cast<const char*>(s) : ""; }

bool inNamespace(const xmlNs* ns, const char* uri) {
    return ns && ns->href && text(ns->href) == uri;
}

class TreeCopier {
  public:
    TreeCopier(Document& document, const SvgLimits& limits) : mDoc(document), mLimits(limits) {}

    Status copy(xmlNode* root) {
        mDoc.root = 0;
        return copyElement(root, kNoElement, 1);
    }

  private:
    Status copyElement(xmlNode* node, uint32_t parent, uint32_t depth) {
        if (depth > mLimits.maxNestingDepth)
            return Status(ErrorCode::kLimitExceeded,
                          "SVG nesting depth over the limit maxNestingDepth = " +
                              std::to_string(mLimits.maxNestingDepth));
        if (mDoc.elements.size() >= mLimits.maxElements)
            return Status(ErrorCode::kLimitExceeded,
                          "SVG element count over the limit maxElements = " +
                              std::to_string(mLimits.maxElements));
        const uint32_t index = static_cast<uint32_t>(mDoc.elements.size());
        mDoc.elements.emplace_back();
        {
            Element& e = mDoc.elements.back();
            e.name = text(node->name);
            // An element without a namespace (as libxml2 leaves the content of an entity
            // reference) belongs to its parent's, as roxmltree and resvg read it.
            e.foreign = node->ns ? !inNamespace(node->ns, kSvgNamespace)
                                 : parent == kNoElement || mDoc.elements[parent].foreign;
            e.parent = parent;
            copyAttributes(node, e);
            if (const std::string* id = e.attribute("id"); id && !e.foreign)
                mDoc.ids.emplace(*id, index);
        }
        if (parent != kNoElement) mDoc.elements[parent].children.push_back(index);
        return copyChildren(node->children, index, depth, 0);
    }

    /// Copies a node list into element `index`; an entity reference's replacement nodes count
    /// as its place's children (libxml2 may keep the reference node).
    Status copyChildren(xmlNode* first, uint32_t index, uint32_t depth, uint32_t entityDepth) {
        for (xmlNode* child = first; child; child = child->next) {
            if (child->type == XML_ELEMENT_NODE) {
                TESSERA_RETURN_IF_ERROR(copyElement(child, index, depth + 1));
            } else if (child->type == XML_TEXT_NODE || child->type == XML_CDATA_SECTION_NODE) {
                Element& e = mDoc.elements[index];
                const std::string data = text(child->content);
                e.text += data;
                const auto before = uint32_t(e.children.size());
                if (!holdsTextContent(e.name)) continue;
                if (e.textRuns.empty() || e.textRuns.back().childrenBefore != before)
                    e.textRuns.push_back({before, data});
                else
                    e.textRuns.back().text += data;
            } else if (child->type == XML_ENTITY_REF_NODE && entityDepth < 8 && child->children) {
                xmlNode* entity = child->children; // the xmlEntity, whose children are content
                if (entity->type == XML_ENTITY_DECL)
                    TESSERA_RETURN_IF_ERROR(
                        copyChildren(entity->children, index, depth, entityDepth + 1));
            }
        }
        return Status::ok();
    }

    static void copyAttributes(xmlNode* node, Element& e) {
        for (xmlAttr* a = node->properties; a; a = a->next) {
            std::string name = text(a->name);
            if (a->ns) {
                if (inNamespace(a->ns, kXlinkNamespace) && name == "href") {
                    if (e.attributes.count("href")) continue; // SVG 2: plain href wins
                } else if (a->ns->prefix && text(a->ns->prefix) == "xml") {
                    name = "xml:" + name;
                } else {
                    continue;
                }
            }
            xmlChar* value = xmlNodeListGetString(node->doc, a->children, 1);
            e.attributes[name] = text(value);
            xmlFree(value);
        }
    }

    Document& mDoc;
    const SvgLimits& mLimits;
};

struct XmlDocFree {
    void operator()(xmlDoc* doc) const { xmlFreeDoc(doc); }
};

/// Inflates gzip data (.svgz) up to `limit` bytes; nullopt when it is not gzip.
Result<std::vector<uint8_t>> gunzip(std::span<const uint8_t> bytes, uint64_t limit) {
    z_stream z{};
    if (inflateInit2(&z, 16 + MAX_WBITS) != Z_OK)
        return Status(ErrorCode::kOutOfMemory, "cannot start zlib");
    std::vector<uint8_t> out;
    z.next_in = const_cast<Bytef*>(bytes.data());
    z.avail_in = static_cast<uInt>(bytes.size());
    uint8_t chunk[65536];
    int rc = Z_OK;
    while (rc != Z_STREAM_END) {
        z.next_out = chunk;
        z.avail_out = sizeof(chunk);
        rc = inflate(&z, Z_NO_FLUSH);
        if (rc != Z_OK && rc != Z_STREAM_END) {
            inflateEnd(&z);
            return Status(ErrorCode::kParse, "svgz: corrupt gzip data");
        }
        out.insert(out.end(), chunk, chunk + (sizeof(chunk) - z.avail_out));
        if (out.size() > limit) {
            inflateEnd(&z);
            return Status(ErrorCode::kLimitExceeded,
                          "svgz: inflated size over the limit maxFileBytes = " +
                              std::to_string(limit));
        }
        if (rc == Z_OK && z.avail_in == 0 && z.avail_out != 0) break; // truncated
    }
    inflateEnd(&z);
    return out;
}

/// libxml2's hook for external entities and DTDs: refuses every one, so that a document can
/// never make the importer read a file or fetch a URL (XXE). Internal entities still expand.
xmlParserInputPtr refuseExternalEntity(const char*, const char*, xmlParserCtxtPtr) {
    return nullptr;
}

struct ParserContextFree {
    void operator()(xmlParserCtxt* ctxt) const { xmlFreeParserCtxt(ctxt); }
};

} // namespace

Result<Document> parseDocument(std::span<const uint8_t> bytes, const SvgLimits& limits) {
    if (bytes.size() > limits.maxFileBytes)
        return Status(ErrorCode::kLimitExceeded,
                      "SVG file size " + std::to_string(bytes.size()) +
                          " over the limit maxFileBytes = " + std::to_string(limits.maxFileBytes));
    std::vector<uint8_t> inflated;
    if (bytes.size() >= 2 && bytes[0] == 0x1f && bytes[1] == 0x8b) {
        auto out = gunzip(bytes, limits.maxFileBytes);
        if (!out) return out.status();
        inflated = std::move(out.value());
        bytes = inflated;
    }
    if (bytes.size() > static_cast<size_t>(INT32_MAX))
        return Status(ErrorCode::kLimitExceeded, "SVG file over 2 GiB");
    // libxml2 wants its global state set up once before threads share it; each parse then
    // has its own context (errors included: nothing is printed, nothing global is set).
    static std::once_flag initialized;
    std::call_once(initialized, [] {
        xmlInitParser();
        xmlSetExternalEntityLoader(refuseExternalEntity);
    });
    std::unique_ptr<xmlParserCtxt, ParserContextFree> ctxt(xmlNewParserCtxt());
    if (!ctxt) return Status(ErrorCode::kOutOfMemory, "cannot create an XML parser");
    const int options = XML_PARSE_NONET | XML_PARSE_NOENT | XML_PARSE_NOERROR |
                        XML_PARSE_NOWARNING | XML_PARSE_NOCDATA;
    std::unique_ptr<xmlDoc, XmlDocFree> xml(
        xmlCtxtReadMemory(ctxt.get(), reinterpret_cast<const char*>(bytes.data()),
                          static_cast<int>(bytes.size()), "document.svg", nullptr, options));
    if (!xml) {
        const xmlError* error = xmlCtxtGetLastError(ctxt.get());
        std::string message = error && error->message ? error->message : "not well-formed XML";
        while (!message.empty() && message.back() == '\n')
            message.pop_back();
        return Status(ErrorCode::kParse, "SVG: " + message);
    }
    xmlNode* root = xmlDocGetRootElement(xml.get());
    if (!root || text(root->name) != "svg" || !inNamespace(root->ns, kSvgNamespace))
        return Status(ErrorCode::kParse, "SVG: the root element is not <svg> in the SVG namespace");
    Document document;
    TreeCopier copier(document, limits);
    if (Status s = copier.copy(root); !s) return s;
    return document;
}

} // namespace tessera::import::svg
