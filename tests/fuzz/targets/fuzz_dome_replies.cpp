// The host side of the dome protocol: a byte stream from the controller through the frame decoder
// and every reply parser.
#include "devices/dome/dome_codec.hpp"
#include "fuzz/fuzz_target.hpp"

MD_FUZZ_TARGET(dome_replies)(const uint8_t* data, size_t size) {
  return mdfuzz::guarded("dome_replies", [&] {
    namespace dome = md::dev::dome;
    dome::FrameDecoder dec;
    // In two pushes, as a serial port delivers it.
    const size_t half = size / 2;
    dec.push(QByteArrayView(reinterpret_cast<const char*>(data), static_cast<qsizetype>(half)));
    for (int pass = 0; pass < 2; ++pass) {
      while (auto f = dec.next()) {
        if (auto a = dome::parseAck(*f)) {
          (void)dome::parseHello(*a);
          (void)dome::parseStatus(*a);
          (void)dome::commandName(a->command);
        }
        if (auto n = dome::parseNak(*f)) (void)dome::errorName(n->error);
        (void)dome::parseEvent(*f);
      }
      if (pass == 0)
        dec.push(QByteArrayView(reinterpret_cast<const char*>(data) + half, static_cast<qsizetype>(size - half)));
    }
  });
}
