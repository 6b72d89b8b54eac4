#include "nodes/security/keystore.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <memory>
#include <sstream>
#include <system_error>

#include "sim/base/atomic_file.hpp"

namespace corvus::security {
namespace fs = std::filesystem;

namespace {

// ---- OpenSSL handles (RAII) ------------------------------------------------------------------

template <auto Free>
struct Deleter {
  template <class T>
  void operator()(T* p) const {
    Free(p);
  }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO_free_all>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7_free>>;
using Ext = std::unique_ptr<X509_EXTENSION, Deleter<X509_EXTENSION_free>>;
using BigNum = std::unique_ptr<BIGNUM, Deleter<BN_free>>;

// The first error OpenSSL queued (and the queue cleared), for a message.
std::string openssl_error() {
  const unsigned long code = ERR_get_error();
  ERR_clear_error();
  if (code == 0) return "unknown OpenSSL error";
  char buf[256];
  ERR_error_string_n(code, buf, sizeof buf);
  return buf;
}

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw SecurityError(file.string() + ": " + what);
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file, "cannot open for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Bio memory_bio(const std::string& text) {
  Bio b(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  if (!b) throw SecurityError("BIO_new_mem_buf: " + openssl_error());
  return b;
}

std::string bio_text(BIO* b) {
  BUF_MEM* mem = nullptr;
  BIO_get_mem_ptr(b, &mem);
  return mem == nullptr ? std::string() : std::string(mem->data, mem->length);
}

Cert load_cert(const fs::path& file) {
  const std::string text = read_text(file);
  Bio in = memory_bio(text);
  Cert c(PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr));
  if (!c) fail(file, "not a PEM certificate (" + openssl_error() + ")");
  return c;
}

Key load_key(const fs::path& file) {
  const std::string text = read_text(file);
  Bio in = memory_bio(text);
  Key k(PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr));
  if (!k) fail(file, "not an unencrypted PEM private key (" + openssl_error() + ")");
  return k;
}

std::string pem_of(X509* cert) {
  Bio out(BIO_new(BIO_s_mem()));
  if (!out || PEM_write_bio_X509(out.get(), cert) != 1)
    throw SecurityError("PEM_write_bio_X509: " + openssl_error());
  return bio_text(out.get());
}

std::string pem_of(EVP_PKEY* key) {
  Bio out(BIO_new(BIO_s_mem()));
  if (!out || PEM_write_bio_PrivateKey(out.get(), key, nullptr, nullptr, 0, nullptr, nullptr) != 1)
    throw SecurityError("PEM_write_bio_PrivateKey: " + openssl_error());
  return bio_text(out.get());
}

// A private key: written whole and readable by its owner only (mode 0600 from creation).
void write_private_file(const fs::path& file, const std::string& text) {
  const std::string tmp = file.string() + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) fail(file, std::string("cannot open for writing (") + std::strerror(errno) + ")");
  std::size_t done = 0;
  bool ok = true;
  while (ok && done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<std::size_t>(n);
  }
  ok = ok && ::fsync(fd) == 0;
  ok = (::close(fd) == 0) && ok;
  if (!ok || ::rename(tmp.c_str(), file.c_str()) != 0) {
    ::unlink(tmp.c_str());
    fail(file, std::string("cannot write (") + std::strerror(errno) + ")");
  }
}

void write_public_file(const fs::path& file, const std::string& text) {
  try {
    write_file_atomically(file.string(), text);
  } catch (const std::exception& e) {
    throw SecurityError(e.what());
  }
}

void make_dirs(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) fail(dir, "cannot create the directory (" + ec.message() + ")");
}

// ---- keys and certificates -------------------------------------------------------------------

// ECDSA over P-256 (prime256v1): one of the two key kinds PKI-DH accepts (spec 9.3.1), and the
// faster to make and to sign with.
Key new_key() {
  Key k(EVP_EC_gen("P-256"));
  if (!k) throw SecurityError("EC key generation: " + openssl_error());
  return k;
}

void add_extension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  Ext ext(X509V3_EXT_conf_nid(nullptr, &ctx, nid, value));
  if (!ext || X509_add_ext(cert, ext.get(), -1) != 1)
    throw SecurityError(std::string("X509 extension ") + OBJ_nid2sn(nid) + ": " + openssl_error());
}

void set_time(ASN1_TIME* t, Seconds when) {
  if (ASN1_TIME_set(t, static_cast<time_t>(when.time_since_epoch().count())) == nullptr)
    throw SecurityError("ASN1_TIME_set: " + openssl_error());
}

// A version-3 certificate for CN=`cn`, with a random positive 63-bit serial, signed with SHA-256
// by `issuer_key` (itself when `issuer` is null: a self-signed CA). The extensions are those
// X509_V_FLAG_X509_STRICT verification asks for: basic constraints, key usage, subject and
// authority key identifiers.
Cert new_cert(std::string_view cn, EVP_PKEY* key, const Validity& v, X509* issuer,
              EVP_PKEY* issuer_key, bool ca) {
  Cert c(X509_new());
  if (!c || X509_set_version(c.get(), X509_VERSION_3) != 1)
    throw SecurityError("X509_new: " + openssl_error());
  BigNum serial(BN_new());
  if (!serial || BN_rand(serial.get(), 63, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY) != 1 ||
      BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(c.get())) == nullptr)
    throw SecurityError("certificate serial: " + openssl_error());
  set_time(X509_getm_notBefore(c.get()), v.not_before);
  set_time(X509_getm_notAfter(c.get()), v.not_after);
  X509_NAME* name = X509_get_subject_name(c.get());
  const std::string cn_text(cn);
  if (X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8,
                                 reinterpret_cast<const unsigned char*>(cn_text.c_str()), -1, -1,
                                 0) != 1)
    throw SecurityError("certificate subject: " + openssl_error());
  X509* signer = issuer != nullptr ? issuer : c.get();
  if (X509_set_issuer_name(c.get(), X509_get_subject_name(signer)) != 1 ||
      X509_set_pubkey(c.get(), key) != 1)
    throw SecurityError("certificate issuer or key: " + openssl_error());
  if (ca) {
    add_extension(c.get(), signer, NID_basic_constraints, "critical,CA:TRUE");
    // digitalSignature: the permissions CA signs the S/MIME documents with its own key.
    add_extension(c.get(), signer, NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature");
  } else {
    add_extension(c.get(), signer, NID_basic_constraints, "critical,CA:FALSE");
    add_extension(c.get(), signer, NID_key_usage, "critical,digitalSignature,keyAgreement");
  }
  add_extension(c.get(), signer, NID_subject_key_identifier, "hash");
  add_extension(c.get(), signer, NID_authority_key_identifier, "keyid:always");
  if (X509_sign(c.get(), issuer_key != nullptr ? issuer_key : key, EVP_sha256()) == 0)
    throw SecurityError("X509_sign: " + openssl_error());
  return c;
}

void write_ca(const fs::path& cert_file, const fs::path& key_file, std::string_view cn,
              const Validity& v) {
  Key key = new_key();
  Cert cert = new_cert(cn, key.get(), v, nullptr, nullptr, true);
  write_private_file(key_file, pem_of(key.get()));
  write_public_file(cert_file, pem_of(cert.get()));
}

std::string asn1_time_text(const ASN1_TIME* t) {
  Bio out(BIO_new(BIO_s_mem()));
  if (!out || ASN1_TIME_print(out.get(), t) != 1) return "?";
  return bio_text(out.get());
}

// Why `cert` (read from `file`) does not verify against the CA certificate in `ca_file`: the
// verifier's own words (expired, not yet valid, signature failure, unknown issuer), or nullopt.
std::optional<std::string> chain_problem(X509* cert, const fs::path& file,
                                         const fs::path& ca_file) {
  Cert ca = load_cert(ca_file);
  Store store(X509_STORE_new());
  StoreCtx ctx(X509_STORE_CTX_new());
  if (!store || !ctx || X509_STORE_add_cert(store.get(), ca.get()) != 1 ||
      X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr) != 1)
    return file.string() + ": cannot set up verification (" + openssl_error() + ")";
  X509_STORE_CTX_set_flags(ctx.get(), X509_V_FLAG_X509_STRICT);
  if (X509_verify_cert(ctx.get()) == 1) return std::nullopt;
  const int err = X509_STORE_CTX_get_error(ctx.get());
  ERR_clear_error();
  std::string why = X509_verify_cert_error_string(err);
  if (err == X509_V_ERR_CERT_HAS_EXPIRED)
    why += " (not after " + asn1_time_text(X509_get0_notAfter(cert)) + ")";
  else if (err == X509_V_ERR_CERT_NOT_YET_VALID)
    why += " (not before " + asn1_time_text(X509_get0_notBefore(cert)) + ")";
  else if (err == X509_V_ERR_CERT_SIGNATURE_FAILURE ||
           err == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT_LOCALLY ||
           err == X509_V_ERR_UNABLE_TO_VERIFY_LEAF_SIGNATURE)
    why += " (not signed by " + ca_file.string() + ")";
  return file.string() + ": " + why;
}

// ---- document text ---------------------------------------------------------------------------

std::string xml_escaped(std::string_view s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string iso8601(Seconds t) {
  const std::time_t tt = static_cast<std::time_t>(t.time_since_epoch().count());
  std::tm tm{};
  ::gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::optional<Seconds> parse_iso8601(const std::string& text) {
  std::tm tm{};
  std::istringstream ss(text);
  ss >> std::get_time(&tm, "%Y-%m-%dT%H:%M:%S");
  if (ss.fail()) return std::nullopt;
  return Seconds(std::chrono::seconds(::timegm(&tm)));
}

std::string domains_xml(DomainRange d, const char* indent) {
  std::ostringstream o;
  o << indent << "<domains>\n"
    << indent << "  <id_range><min>" << d.min << "</min><max>" << d.max << "</max></id_range>\n"
    << indent << "</domains>\n";
  return o.str();
}

// The text of the first <tag>...</tag> in `xml`, or nullopt.
std::optional<std::string> element_text(const std::string& xml, std::string_view tag) {
  const std::string open = "<" + std::string(tag) + ">";
  const std::string close = "</" + std::string(tag) + ">";
  const auto a = xml.find(open);
  if (a == std::string::npos) return std::nullopt;
  const auto b = xml.find(close, a + open.size());
  if (b == std::string::npos) return std::nullopt;
  return xml.substr(a + open.size(), b - a - open.size());
}

// Fast DDS 2.9 reads a grant's dates with mktime, as local time: the document's not_before is a
// day earlier than the certificate's, so that no time zone makes a fresh grant not yet valid.
constexpr std::chrono::hours kGrantSkew{24};

}  // namespace

Validity validity_for_days(int days, std::optional<Seconds> not_before) {
  const Seconds start =
      not_before ? *not_before
                 : std::chrono::floor<std::chrono::seconds>(std::chrono::system_clock::now()) -
                       std::chrono::minutes(5);
  return {start, start + std::chrono::days(days)};
}

KeystorePaths::KeystorePaths(fs::path root) : root_(fs::absolute(std::move(root))) {}

fs::path KeystorePaths::enclave(std::string_view node) const {
  return root_ / "enclaves" / std::string(node);
}

fs::path KeystorePaths::permissions_xml(std::string_view node, std::string_view variant) const {
  return enclave(node) / (variant.empty() ? std::string("permissions.xml")
                                          : "permissions." + std::string(variant) + ".xml");
}

fs::path KeystorePaths::permissions(std::string_view node, std::string_view variant) const {
  return enclave(node) / (variant.empty() ? std::string("permissions.p7s")
                                          : "permissions." + std::string(variant) + ".p7s");
}

std::string subject_name(std::string_view node) {
  return "CN=" + std::string(node);
}

std::optional<std::string> node_name_problem(std::string_view node) {
  if (node.empty()) return "an enclave needs a node name";
  for (const char c : node) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok)
      return "node name '" + std::string(node) + "': expected letters, digits, '_' and '-' only";
  }
  return std::nullopt;
}

std::string governance_xml(DomainRange domains) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<!-- corvus governance (generated by corvus security create-keystore) -->\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation="
       "\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
       "  <domain_access_rules>\n"
       "    <domain_rule>\n"
    << domains_xml(domains, "      ")
    << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
       "      <enable_join_access_control>true</enable_join_access_control>\n"
       "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
       "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
       "      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>\n"
       "      <topic_access_rules>\n"
       "        <topic_rule>\n"
       "          <topic_expression>*</topic_expression>\n"
       "          <enable_discovery_protection>true</enable_discovery_protection>\n"
       "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
       "          <enable_read_access_control>true</enable_read_access_control>\n"
       "          <enable_write_access_control>true</enable_write_access_control>\n"
       "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
       "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
       "        </topic_rule>\n"
       "      </topic_access_rules>\n"
       "    </domain_rule>\n"
       "  </domain_access_rules>\n"
       "</dds>\n";
  return o.str();
}

std::string permissions_xml(std::string_view node, const Rights& rights, DomainRange domains,
                            const Validity& validity) {
  const auto topics = [](const char* kind, const std::vector<std::string>& names) {
    if (names.empty()) return std::string();
    std::string s = std::string("        <") + kind + ">\n          <topics>\n";
    for (const std::string& t : names) s += "            <topic>" + xml_escaped(t) + "</topic>\n";
    return s + "          </topics>\n        </" + kind + ">\n";
  };
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<!-- corvus permissions of "
    << xml_escaped(node)
    << " (generated from the scenario topology) -->\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation="
       "\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
       "  <permissions>\n"
       "    <grant name=\""
    << xml_escaped(node) << "\">\n"
    << "      <subject_name>" << xml_escaped(subject_name(node)) << "</subject_name>\n"
    << "      <validity>\n"
    << "        <not_before>" << iso8601(validity.not_before - kGrantSkew) << "</not_before>\n"
    << "        <not_after>" << iso8601(validity.not_after) << "</not_after>\n"
    << "      </validity>\n"
    << "      <allow_rule>\n"
    << domains_xml(domains, "        ") << topics("publish", rights.publish)
    << topics("subscribe", rights.subscribe) << "      </allow_rule>\n"
    << "      <default>DENY</default>\n"
       "    </grant>\n"
       "  </permissions>\n"
       "</dds>\n";
  return o.str();
}

std::string smime_sign(const std::string& text, const fs::path& cert_pem, const fs::path& key_pem) {
  Cert cert = load_cert(cert_pem);
  Key key = load_key(key_pem);
  constexpr int flags = PKCS7_DETACHED | PKCS7_TEXT;
  Bio data = memory_bio(text);
  Pkcs7 p7(PKCS7_sign(cert.get(), key.get(), nullptr, data.get(), flags));
  if (!p7) fail(cert_pem, "S/MIME signing failed (" + openssl_error() + ")");
  Bio out(BIO_new(BIO_s_mem()));
  Bio again = memory_bio(text);
  if (!out || SMIME_write_PKCS7(out.get(), p7.get(), again.get(), flags) != 1)
    throw SecurityError("SMIME_write_PKCS7: " + openssl_error());
  return bio_text(out.get());
}

std::string smime_verified_text(const fs::path& signed_file, const fs::path& ca_cert_pem) {
  const std::string text = read_text(signed_file);
  Bio in = memory_bio(text);
  BIO* content_raw = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &content_raw));
  Bio content(content_raw);
  if (!p7) fail(signed_file, "not an S/MIME signed document (" + openssl_error() + ")");
  Cert ca = load_cert(ca_cert_pem);
  Store store(X509_STORE_new());
  Bio out(BIO_new(BIO_s_mem()));
  if (!store || !out || X509_STORE_add_cert(store.get(), ca.get()) != 1)
    throw SecurityError("X509_STORE: " + openssl_error());
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1)
    fail(signed_file, "signature does not verify against " + ca_cert_pem.string() + " (" +
                          openssl_error() + ")");
  return bio_text(out.get());
}

bool is_keystore(const fs::path& dir) {
  const KeystorePaths p(dir);
  for (const fs::path& f : {p.identity_ca_cert(), p.identity_ca_key(), p.permissions_ca_cert(),
                            p.permissions_ca_key(), p.governance()}) {
    std::error_code ec;
    if (!fs::is_regular_file(f, ec)) return false;
  }
  return true;
}

void create_keystore(const fs::path& dir, const KeystoreOptions& options) {
  const KeystorePaths p(dir);
  std::error_code ec;
  if (fs::exists(p.root() / "ca", ec))
    fail(p.root() / "ca", "a keystore exists here already; remove it or choose another directory");
  if (options.domains.min < 0 || options.domains.max > 232 ||
      options.domains.min > options.domains.max)
    throw SecurityError("domain range " + std::to_string(options.domains.min) + ".." +
                        std::to_string(options.domains.max) + ": expected 0 <= min <= max <= 232");
  make_dirs(p.root() / "ca");
  make_dirs(p.root() / "enclaves");
  write_ca(p.identity_ca_cert(), p.identity_ca_key(), "corvus identity CA", options.validity);
  write_ca(p.permissions_ca_cert(), p.permissions_ca_key(), "corvus permissions CA",
           options.validity);
  const std::string governance = governance_xml(options.domains);
  write_public_file(p.governance_xml(), governance);
  write_public_file(p.governance(),
                    smime_sign(governance, p.permissions_ca_cert(), p.permissions_ca_key()));
}

void create_enclave(const fs::path& dir, std::string_view node, const EnclaveOptions& options) {
  if (auto why = node_name_problem(node)) throw SecurityError(*why);
  const KeystorePaths p(dir);
  if (!is_keystore(dir))
    fail(p.root(), "not a keystore (corvus security create-keystore makes one)");
  make_dirs(p.enclave(node));
  bool keep = false;
  if (options.keep_identity) {
    std::error_code ec;
    keep = fs::is_regular_file(p.cert(node), ec) && fs::is_regular_file(p.key(node), ec);
    if (keep) {
      Cert cert = load_cert(p.cert(node));
      keep = !chain_problem(cert.get(), p.cert(node), p.identity_ca_cert()) &&
             X509_check_private_key(cert.get(), load_key(p.key(node)).get()) == 1;
      ERR_clear_error();
    }
  }
  if (!keep) {
    Cert ca = load_cert(p.identity_ca_cert());
    Key ca_key = load_key(p.identity_ca_key());
    Key key = new_key();
    Cert cert = new_cert(node, key.get(), options.validity, ca.get(), ca_key.get(), false);
    write_private_file(p.key(node), pem_of(key.get()));
    write_public_file(p.cert(node), pem_of(cert.get()));
  }
  if (auto why = node_name_problem(options.variant); why && !options.variant.empty())
    throw SecurityError("grant variant: " + *why);
  const std::string doc = permissions_xml(node, options.rights, options.domains, options.validity);
  write_public_file(p.permissions_xml(node, options.variant), doc);
  write_public_file(p.permissions(node, options.variant),
                    smime_sign(doc, p.permissions_ca_cert(), p.permissions_ca_key()));
}

std::optional<std::string> enclave_problem(const fs::path& dir, std::string_view node,
                                           const fs::path& permissions) {
  if (auto why = node_name_problem(node)) return why;
  const KeystorePaths p(dir);
  const fs::path grant_file = permissions.empty() ? p.permissions(node) : permissions;
  try {
    for (const fs::path& f : {p.identity_ca_cert(), p.permissions_ca_cert(), p.governance(),
                              p.cert(node), p.key(node), grant_file}) {
      std::error_code ec;
      if (!fs::is_regular_file(f, ec))
        return f.string() + ": missing (node '" + std::string(node) +
               "' has no enclave in this keystore? corvus security create-enclave makes one)";
    }
    Cert cert = load_cert(p.cert(node));
    if (auto why = chain_problem(cert.get(), p.cert(node), p.identity_ca_cert())) return why;
    Key key = load_key(p.key(node));
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
      ERR_clear_error();
      return p.key(node).string() + ": not the private key of " + p.cert(node).string();
    }
    (void)smime_verified_text(p.governance(), p.permissions_ca_cert());
    const std::string grant = smime_verified_text(grant_file, p.permissions_ca_cert());
    const auto subject = element_text(grant, "subject_name");
    if (!subject) return grant_file.string() + ": no subject_name in its grant";
    if (*subject != subject_name(node))
      return grant_file.string() + ": grant for '" + *subject + "', the certificate is '" +
             subject_name(node) + "'";
    const auto before = element_text(grant, "not_before");
    const auto after = element_text(grant, "not_after");
    const auto t0 = before ? parse_iso8601(*before) : std::nullopt;
    const auto t1 = after ? parse_iso8601(*after) : std::nullopt;
    if (!t0 || !t1) return grant_file.string() + ": grant without a readable validity";
    const auto now = std::chrono::floor<std::chrono::seconds>(std::chrono::system_clock::now());
    if (now < *t0) return grant_file.string() + ": grant not valid before " + *before;
    if (now > *t1) return grant_file.string() + ": grant expired at " + *after;
  } catch (const SecurityError& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

}  // namespace corvus::security
