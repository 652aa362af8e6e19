#include "server/auth_tls.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <fstream>
#include <memory>
#include <sstream>

#include "absl/strings/str_cat.h"

namespace headtrack::server {
namespace {

struct BioFree {
  void operator()(BIO* b) const { BIO_free(b); }
};
struct X509Free {
  void operator()(X509* x) const { X509_free(x); }
};
struct KeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
using BioPtr = std::unique_ptr<BIO, BioFree>;
using X509Ptr = std::unique_ptr<X509, X509Free>;
using KeyPtr = std::unique_ptr<EVP_PKEY, KeyFree>;

std::string Named(const std::string& flag, const std::string& path) { return absl::StrCat(flag, " \"", path, "\""); }

absl::StatusOr<std::string> ReadPem(const std::string& flag, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::InvalidArgumentError(absl::StrCat(Named(flag, path), ": cannot read the file"));
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) return absl::InvalidArgumentError(absl::StrCat(Named(flag, path), ": cannot read the file"));
  return contents.str();
}

BioPtr MemoryBio(const std::string& pem) { return BioPtr(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size()))); }

// Refuses to prompt for a passphrase: an encrypted key simply fails to load.
int NoPassphrase(char*, int, int, void*) { return 0; }

// The first certificate of `pem`, after checking that it has at least one and none has expired.
absl::StatusOr<X509Ptr> FirstCertificate(const std::string& flag, const std::string& path, const std::string& pem) {
  BioPtr bio = MemoryBio(pem);
  X509Ptr first;
  int count = 0;
  for (;;) {
    X509Ptr cert(PEM_read_bio_X509(bio.get(), nullptr, NoPassphrase, nullptr));
    if (cert == nullptr) break;
    ++count;
    if (X509_cmp_current_time(X509_get0_notAfter(cert.get())) < 0) {
      ERR_clear_error();
      return absl::InvalidArgumentError(
          absl::StrCat(Named(flag, path), ": certificate ", count, " in the file has expired"));
    }
    if (first == nullptr) first = std::move(cert);
  }
  ERR_clear_error();  // the end of the file reads as an error
  if (first == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat(Named(flag, path), ": no PEM certificate in the file"));
  }
  return first;
}

}  // namespace

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(const TlsFiles& files) {
  if (files.cert_file.empty() && files.key_file.empty() && files.client_ca_file.empty()) {
    return grpc::InsecureServerCredentials();
  }
  if (files.cert_file.empty() != files.key_file.empty()) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key must be given together");
  }
  if (files.cert_file.empty()) return absl::InvalidArgumentError("--tls-client-ca needs --tls-cert and --tls-key");
  absl::StatusOr<std::string> cert_pem = ReadPem("--tls-cert", files.cert_file);
  if (!cert_pem.ok()) return cert_pem.status();
  absl::StatusOr<std::string> key_pem = ReadPem("--tls-key", files.key_file);
  if (!key_pem.ok()) return key_pem.status();
  absl::StatusOr<X509Ptr> leaf = FirstCertificate("--tls-cert", files.cert_file, *cert_pem);
  if (!leaf.ok()) return leaf.status();
  BioPtr key_bio = MemoryBio(*key_pem);
  KeyPtr key(PEM_read_bio_PrivateKey(key_bio.get(), nullptr, NoPassphrase, nullptr));
  ERR_clear_error();
  if (key == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat(Named("--tls-key", files.key_file), ": no unencrypted PEM private key in the file"));
  }
  if (X509_check_private_key(leaf->get(), key.get()) != 1) {
    ERR_clear_error();
    return absl::InvalidArgumentError(absl::StrCat(Named("--tls-key", files.key_file),
                                                   " is not the key of the certificate in ",
                                                   Named("--tls-cert", files.cert_file)));
  }

  grpc::SslServerCredentialsOptions options(files.client_ca_file.empty()
                                                ? GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE
                                                : GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY);
  if (!files.client_ca_file.empty()) {
    absl::StatusOr<std::string> ca_pem = ReadPem("--tls-client-ca", files.client_ca_file);
    if (!ca_pem.ok()) return ca_pem.status();
    absl::StatusOr<X509Ptr> ca = FirstCertificate("--tls-client-ca", files.client_ca_file, *ca_pem);
    if (!ca.ok()) return ca.status();
    options.pem_root_certs = *std::move(ca_pem);
  }
  options.pem_key_cert_pairs.push_back({*std::move(key_pem), *std::move(cert_pem)});
  return grpc::SslServerCredentials(options);
}

}  // namespace headtrack::server
