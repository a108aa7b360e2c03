#include "core/signature.h"

#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "core/cbor.h"

namespace rmx::core {
namespace {

// A throwaway PKI in a temp directory: a CA and robots, with EC P-256 or Ed25519 keys.
class Pki {
 public:
  explicit Pki(const char* alg) : alg_(alg) {
    char tmpl[] = "/tmp/rmx-pki-XXXXXX";
    dir_ = mkdtemp(tmpl);
    ca_key_ = NewKey();
    ca_ = MakeCert("rmx team CA", ca_key_, nullptr, ca_key_, 0, 3650);
    Save("ca", ca_, ca_key_);
  }
  ~Pki() {
    X509_free(ca_);
    EVP_PKEY_free(ca_key_);
    std::filesystem::remove_all(dir_);
  }
  // Writes <name>.pem / <name>.key for a robot certificate issued by this CA (or by `other`).
  void Robot(const std::string& name, const std::string& cn, long days_from = -1, long days_to = 365, Pki* other = nullptr) {
    EVP_PKEY* key = NewKey();
    X509* cert = MakeCert(cn, key, other ? other->ca_ : ca_, other ? other->ca_key_ : ca_key_, days_from, days_to);
    Save(name, cert, key);
    X509_free(cert);
    EVP_PKEY_free(key);
  }
  std::string Pem(const std::string& name) const { return dir_ + "/" + name + ".pem"; }
  std::string Key(const std::string& name) const { return dir_ + "/" + name + ".key"; }

 private:
  EVP_PKEY* NewKey() { return std::string(alg_) == "EC" ? EVP_PKEY_Q_keygen(nullptr, nullptr, "EC", "P-256")
                                                        : EVP_PKEY_Q_keygen(nullptr, nullptr, alg_); }
  X509* MakeCert(const std::string& cn, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key, long from, long to) {
    X509* c = X509_new();
    X509_set_version(c, 2);
    ASN1_INTEGER_set(X509_get_serialNumber(c), ++serial_);
    X509_gmtime_adj(X509_getm_notBefore(c), from * 86400L);
    X509_gmtime_adj(X509_getm_notAfter(c), to * 86400L);
    X509_NAME* n = X509_get_subject_name(c);
    X509_NAME_add_entry_by_txt(n, "O", MBSTRING_ASC, reinterpret_cast<const unsigned char*>("rmx"), -1, -1, 0);
    X509_NAME_add_entry_by_txt(n, "CN", MBSTRING_ASC, reinterpret_cast<const unsigned char*>(cn.c_str()), -1, -1, 0);
    X509_set_issuer_name(c, issuer ? X509_get_subject_name(issuer) : n);
    X509_set_pubkey(c, key);
    X509_sign(c, issuer_key, std::string(alg_) == "EC" ? EVP_sha256() : nullptr);
    return c;
  }
  void Save(const std::string& name, X509* cert, EVP_PKEY* key) {
    FILE* f = std::fopen(Pem(name).c_str(), "w");
    PEM_write_X509(f, cert);
    std::fclose(f);
    f = std::fopen(Key(name).c_str(), "w");
    PEM_write_PrivateKey(f, key, nullptr, nullptr, 0, nullptr, nullptr);
    std::fclose(f);
  }
  const char* alg_;
  std::string dir_;
  EVP_PKEY* ca_key_ = nullptr;
  X509* ca_ = nullptr;
  long serial_ = 0;
};

WireModel Sealed(const std::string& owner) {
  Model m;
  m.owner = owner;
  m.learner = "color";
  m.kind = "property";
  m.version = 4;
  m.feature_space = {"r", "g", "b"};
  m.payload = ToCbor({{"x", 1}});
  return Seal(m);
}

class SignatureTest : public ::testing::TestWithParam<const char*> {};

TEST_P(SignatureTest, OwnersSignatureVerifiesAlsoWhenRelayedAndAnyEditBreaksIt) {
  Pki pki(GetParam());
  pki.Robot("a", "robot-a");
  auto signer = ModelSigner::Load(pki.Pem("a"), pki.Key("a"));
  ASSERT_TRUE(signer.ok()) << signer.status().ToString();
  auto trust = TeamTrust::Load(pki.Pem("ca"));
  ASSERT_TRUE(trust.ok()) << trust.status().ToString();
  WireModel w = Sealed("robot-a");
  EXPECT_EQ((*trust)->VerifyModel(w), SignatureVerdict::kUnsigned);
  ASSERT_TRUE((*signer)->Sign(w).ok());
  std::string why;
  EXPECT_EQ((*trust)->VerifyModel(w, &why), SignatureVerdict::kOk) << why;
  // A relay passes the envelope on unchanged: it still verifies as robot-a's.
  WireModel relayed = w;
  EXPECT_EQ((*trust)->VerifyModel(relayed), SignatureVerdict::kOk);
  // Any change of a signed field, with the checksum recomputed by the forger, breaks it.
  WireModel v = w;
  v.version = 5;
  v.checksum = ComputeChecksum(v);
  EXPECT_EQ((*trust)->VerifyModel(v), SignatureVerdict::kBadSignature);
  WireModel p = w;
  p.payload.push_back(0);
  p.checksum = ComputeChecksum(p);
  EXPECT_EQ((*trust)->VerifyModel(p), SignatureVerdict::kBadSignature);
  WireModel garbage = w;
  garbage.signature = {1, 2, 3};
  EXPECT_EQ((*trust)->VerifyModel(garbage), SignatureVerdict::kBadSignature);
}

TEST_P(SignatureTest, ForeignCaWrongSubjectExpiredAndRevokedAreRefused) {
  Pki pki(GetParam()), outsider(GetParam());
  pki.Robot("a", "robot-a");
  pki.Robot("c", "robot-c");
  pki.Robot("old", "robot-o", -30, -1);
  pki.Robot("x", "robot-a", -1, 365, &outsider);  // robot-a's name, another CA
  auto trust = TeamTrust::Load(pki.Pem("ca"));
  ASSERT_TRUE(trust.ok());
  auto c = ModelSigner::Load(pki.Pem("c"), pki.Key("c"));
  ASSERT_TRUE(c.ok());
  WireModel by_c = Sealed("robot-c");
  ASSERT_TRUE((*c)->Sign(by_c).ok());
  // robot-c signs a model that claims to be robot-a's: its certificate's subject gives it away.
  WireModel forged = Sealed("robot-a");
  EXPECT_FALSE((*c)->Sign(forged).ok());
  forged.signature = by_c.signature;
  EXPECT_EQ((*trust)->VerifyModel(forged), SignatureVerdict::kWrongSigner);
  auto x = ModelSigner::Load(pki.Pem("x"), pki.Key("x"));
  ASSERT_TRUE(x.ok());
  WireModel foreign = Sealed("robot-a");
  ASSERT_TRUE((*x)->Sign(foreign).ok());
  EXPECT_EQ((*trust)->VerifyModel(foreign), SignatureVerdict::kBadCertificate);
  auto old = ModelSigner::Load(pki.Pem("old"), pki.Key("old"));
  ASSERT_TRUE(old.ok());
  WireModel expired = Sealed("robot-o");
  ASSERT_TRUE((*old)->Sign(expired).ok());
  EXPECT_EQ((*trust)->VerifyModel(expired), SignatureVerdict::kBadCertificate);

  // The CA revokes robot-c: its models are refused; a list not signed by the CA changes nothing.
  auto ca = ModelSigner::Load(pki.Pem("ca"), pki.Key("ca"));
  ASSERT_TRUE(ca.ok());
  RevocationList list{1, 1000, {"robot-c"}};
  Bytes body = EncodeRevocationList(list);
  auto by_robot = (*c)->SignBytes(body);
  EXPECT_FALSE((*trust)->VerifyRevocationList(body, *by_robot).ok());
  auto sig = SignRevocationList(**ca, list);
  ASSERT_TRUE(sig.ok());
  auto verified = (*trust)->VerifyRevocationList(body, *sig);
  ASSERT_TRUE(verified.ok()) << verified.status().ToString();
  EXPECT_EQ((*trust)->VerifyModel(by_c), SignatureVerdict::kOk);
  EXPECT_TRUE((*trust)->Adopt(*verified));
  EXPECT_FALSE((*trust)->Adopt(*verified));  // same serial: nothing new
  EXPECT_EQ((*trust)->VerifyModel(by_c), SignatureVerdict::kRevoked);
  // An older list never undoes a newer one.
  EXPECT_FALSE((*trust)->Adopt(RevocationList{0, 0, {}}));
  EXPECT_TRUE((*trust)->IsRevoked("robot-c"));
}

INSTANTIATE_TEST_SUITE_P(Keys, SignatureTest, ::testing::Values("EC", "ED25519"));

}  // namespace
}  // namespace rmx::core
