#include "core/signature.h"

#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/cbor.h"

namespace rmx::core {
namespace {

constexpr char kEnvelopeTag[] = "rmx model signature v1";
constexpr char kRevocationTag[] = "rmx revocation list v1";

Result<std::string> ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Io("cannot read " + path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

X509* ParsePemCert(const std::string& pem) {
  BIO* bio = BIO_new_mem_buf(pem.data(), int(pem.size()));
  X509* c = PEM_read_bio_X509(bio, nullptr, nullptr, nullptr);
  BIO_free(bio);
  return c;
}

std::string CommonName(X509* cert) {
  char cn[256] = {0};
  if (X509_NAME_get_text_by_NID(X509_get_subject_name(cert), NID_commonName, cn, sizeof cn) < 0) return "";
  return cn;
}

// Ed25519 signs the message itself; EC and RSA keys sign its SHA-256.
const EVP_MD* DigestFor(EVP_PKEY* key) { return EVP_PKEY_get_id(key) == EVP_PKEY_ED25519 ? nullptr : EVP_sha256(); }

bool Verify(EVP_PKEY* key, const Bytes& message, const Bytes& sig) {
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  bool ok = ctx && EVP_DigestVerifyInit(ctx, nullptr, DigestFor(key), nullptr, key) == 1 &&
            EVP_DigestVerify(ctx, sig.data(), sig.size(), message.data(), message.size()) == 1;
  EVP_MD_CTX_free(ctx);
  return ok;
}

void Append(Bytes& out, const void* data, size_t n) {
  const auto* p = static_cast<const uint8_t*>(data);
  out.insert(out.end(), p, p + n);
}

void AppendU64(Bytes& out, uint64_t v) {
  for (int i = 0; i < 8; i++) out.push_back(uint8_t(v >> (8 * i)));
}

void AppendString(Bytes& out, const std::string& s) {
  AppendU64(out, s.size());
  Append(out, s.data(), s.size());
}

Bytes Tagged(const char* tag, const Bytes& body) {
  Bytes out;
  AppendString(out, tag);
  AppendU64(out, body.size());
  Append(out, body.data(), body.size());
  return out;
}

}  // namespace

Bytes SignedEnvelopeBytes(const WireModel& w) {
  Bytes out;
  AppendString(out, kEnvelopeTag);
  AppendString(out, w.owner);
  AppendString(out, w.learner);
  AppendString(out, w.kind);
  AppendU64(out, w.version);
  AppendU64(out, w.schema);
  AppendString(out, w.checksum);
  return out;
}

const char* VerdictName(SignatureVerdict v) {
  switch (v) {
    case SignatureVerdict::kOk: return "ok";
    case SignatureVerdict::kUnsigned: return "unsigned";
    case SignatureVerdict::kBadCertificate: return "bad_certificate";
    case SignatureVerdict::kWrongSigner: return "wrong_signer";
    case SignatureVerdict::kBadSignature: return "bad_signature";
    case SignatureVerdict::kRevoked: return "revoked";
  }
  return "unknown";
}

// ---- ModelSigner ------------------------------------------------------------------------------------

Result<std::unique_ptr<ModelSigner>> ModelSigner::Load(const std::string& cert_path, const std::string& key_path) {
  RMX_ASSIGN_OR_RETURN(std::string cert_pem, ReadText(cert_path));
  RMX_ASSIGN_OR_RETURN(std::string key_pem, ReadText(key_path));
  X509* cert = ParsePemCert(cert_pem);
  if (!cert) return Status::InvalidArgument(cert_path + ": not a PEM certificate");
  BIO* bio = BIO_new_mem_buf(key_pem.data(), int(key_pem.size()));
  EVP_PKEY* key = PEM_read_bio_PrivateKey(bio, nullptr, nullptr, nullptr);
  BIO_free(bio);
  if (!key) {
    X509_free(cert);
    return Status::InvalidArgument(key_path + ": not a PEM private key (unencrypted)");
  }
  std::unique_ptr<ModelSigner> s(new ModelSigner);
  s->key_ = key;
  if (X509_check_private_key(cert, key) != 1) {
    X509_free(cert);
    return Status::InvalidArgument(key_path + ": the key does not belong to the certificate " + cert_path);
  }
  s->subject_ = CommonName(cert);
  unsigned char* der = nullptr;
  const int n = i2d_X509(cert, &der);
  if (n > 0) s->cert_der_.assign(der, der + n);
  OPENSSL_free(der);
  X509_free(cert);
  if (s->subject_.empty()) return Status::InvalidArgument(cert_path + ": the certificate has no common name");
  return s;
}

ModelSigner::~ModelSigner() { EVP_PKEY_free(static_cast<EVP_PKEY*>(key_)); }

Result<Bytes> ModelSigner::SignBytes(const Bytes& message) const {
  auto* key = static_cast<EVP_PKEY*>(key_);
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  size_t n = 0;
  Bytes sig;
  bool ok = ctx && EVP_DigestSignInit(ctx, nullptr, DigestFor(key), nullptr, key) == 1 &&
            EVP_DigestSign(ctx, nullptr, &n, message.data(), message.size()) == 1;
  if (ok) {
    sig.resize(n);
    ok = EVP_DigestSign(ctx, sig.data(), &n, message.data(), message.size()) == 1;
    sig.resize(n);
  }
  EVP_MD_CTX_free(ctx);
  if (!ok) return Status::Internal("OpenSSL could not sign");
  return sig;
}

Status ModelSigner::Sign(WireModel& wire) const {
  if (wire.owner != subject_)
    return Status::InvalidArgument("cannot sign a model of " + wire.owner + " with the certificate of " + subject_);
  RMX_ASSIGN_OR_RETURN(Bytes sig, SignBytes(SignedEnvelopeBytes(wire)));
  wire.signature = ToCbor({{"cert", Json::binary(cert_der_)}, {"sig", Json::binary(sig)}});
  return Status::Ok();
}

// ---- TeamTrust ---------------------------------------------------------------------------------------

Result<std::unique_ptr<TeamTrust>> TeamTrust::Load(const std::string& ca_path) {
  RMX_ASSIGN_OR_RETURN(std::string pem, ReadText(ca_path));
  X509* ca = ParsePemCert(pem);
  if (!ca) return Status::InvalidArgument(ca_path + ": not a PEM certificate");
  std::unique_ptr<TeamTrust> t(new TeamTrust);
  t->ca_ = ca;
  return t;
}

TeamTrust::~TeamTrust() { X509_free(static_cast<X509*>(ca_)); }

SignatureVerdict TeamTrust::VerifyModel(const WireModel& wire, std::string* detail) const {
  auto say = [&](SignatureVerdict v, const std::string& why) {
    if (detail) *detail = why;
    return v;
  };
  if (wire.signature.empty()) return say(SignatureVerdict::kUnsigned, "the model carries no signature");
  // Bounded, untrusted CBOR: two byte strings only.
  auto doc = FromCbor(wire.signature);
  if (!doc.ok() || !doc->is_object() || !doc->contains("cert") || !doc->contains("sig") || !(*doc)["cert"].is_binary() ||
      !(*doc)["sig"].is_binary())
    return say(SignatureVerdict::kBadSignature, "the signature field does not decode");
  const Bytes& der = (*doc)["cert"].get_binary();
  const Bytes& sig = (*doc)["sig"].get_binary();
  const unsigned char* p = der.data();
  X509* cert = d2i_X509(nullptr, &p, long(der.size()));
  if (!cert) return say(SignatureVerdict::kBadCertificate, "the signer certificate does not parse");
  struct Free { X509* c; ~Free() { X509_free(c); } } free_cert{cert};
  auto* ca = static_cast<X509*>(ca_);
  EVP_PKEY* ca_key = X509_get0_pubkey(ca);
  if (!ca_key || X509_verify(cert, ca_key) != 1 || X509_check_issued(ca, cert) != X509_V_OK)
    return say(SignatureVerdict::kBadCertificate, "the signer certificate was not issued by the team CA");
  if (X509_cmp_current_time(X509_get0_notBefore(cert)) >= 0 || X509_cmp_current_time(X509_get0_notAfter(cert)) <= 0)
    return say(SignatureVerdict::kBadCertificate, "the signer certificate is not valid now");
  const std::string cn = CommonName(cert);
  if (cn != wire.owner)
    return say(SignatureVerdict::kWrongSigner, "signed by " + cn + ", but the model is " + wire.owner + "'s");
  if (IsRevoked(cn)) return say(SignatureVerdict::kRevoked, cn + " is on the team's revocation list");
  EVP_PKEY* key = X509_get0_pubkey(cert);
  if (!key || !Verify(key, SignedEnvelopeBytes(wire), sig))
    return say(SignatureVerdict::kBadSignature, "the signature does not match the envelope");
  return say(SignatureVerdict::kOk, "signed by " + cn);
}

Bytes EncodeRevocationList(const RevocationList& list) {
  return ToCbor({{"v", 1}, {"serial", list.serial}, {"issued_ms", list.issued_ms}, {"revoked", list.revoked}});
}

Result<RevocationList> TeamTrust::VerifyRevocationList(const Bytes& body, const Bytes& signature) const {
  EVP_PKEY* ca_key = X509_get0_pubkey(static_cast<X509*>(ca_));
  if (!ca_key || !Verify(ca_key, Tagged(kRevocationTag, body), signature))
    return Status::Corrupt("revocation list not signed by the team CA");
  RMX_ASSIGN_OR_RETURN(Json doc, FromCbor(body));
  RevocationList l;
  RMX_ASSIGN_OR_RETURN(int64_t serial, IntField(doc, "serial"));
  RMX_ASSIGN_OR_RETURN(l.issued_ms, IntField(doc, "issued_ms"));
  RMX_ASSIGN_OR_RETURN(std::vector<std::string> revoked, StringsField(doc, "revoked"));
  if (serial < 0) return Status::Corrupt("revocation list serial is negative");
  l.serial = uint64_t(serial);
  l.revoked.insert(revoked.begin(), revoked.end());
  return l;
}

bool TeamTrust::Adopt(const RevocationList& list) {
  std::lock_guard<std::mutex> lock(mu_);
  if (list.serial <= revocations_.serial) return false;
  revocations_ = list;
  return true;
}

bool TeamTrust::IsRevoked(const std::string& robot_id) const {
  std::lock_guard<std::mutex> lock(mu_);
  return revocations_.revoked.count(robot_id) > 0;
}

uint64_t TeamTrust::revocation_serial() const {
  std::lock_guard<std::mutex> lock(mu_);
  return revocations_.serial;
}

Result<Bytes> SignRevocationList(const ModelSigner& ca, const RevocationList& list) {
  return ca.SignBytes(Tagged(kRevocationTag, EncodeRevocationList(list)));
}

}  // namespace rmx::core
