#include "skelnav/io/gzip_piece_index.hpp"

#include <libdeflate.h>
#include <zlib.h>

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <iterator>
#include <memory>
#include <mutex>
#include <thread>

#include "skelnav/core/huge_pages.hpp"

namespace skelnav::gzip_index {
namespace {

void put16(std::vector<unsigned char>& out, uint32_t v) {
  out.push_back(static_cast<unsigned char>(v));
  out.push_back(static_cast<unsigned char>(v >> 8));
}
void put32(std::vector<unsigned char>& out, uint32_t v) {
  put16(out, v & 0xFFFF);
  put16(out, v >> 16);
}
uint32_t get16(const unsigned char* p) { return uint32_t{p[0]} | uint32_t{p[1]} << 8; }
uint32_t get32(const unsigned char* p) { return get16(p) | get16(p + 2) << 16; }

constexpr uint32_t kVersion = 1;

}  // namespace

std::vector<unsigned char> extra_field(const std::vector<Piece>& pieces) {
  if (pieces.size() > kMaxPieces) return {};
  const auto len = static_cast<uint32_t>(8 + 8 * pieces.size());
  std::vector<unsigned char> out;
  put16(out, 4 + len);  // XLEN
  out.push_back('S');
  out.push_back('k');
  put16(out, len);
  put32(out, kVersion);
  put32(out, static_cast<uint32_t>(pieces.size()));
  for (const Piece& p : pieces) {
    put32(out, p.compressed_bytes);
    put32(out, p.decompressed_bytes);
  }
  return out;
}

std::optional<Header> parse_indexed_header(const unsigned char* d, size_t available) {
  // ID1 ID2 CM FLG MTIME(4) XFL OS, then XLEN: deflate, FEXTRA only (no name, comment or CRC16,
  // which skelnav never writes).
  if (available < 12 || d[0] != 0x1f || d[1] != 0x8b || d[2] != 8 || d[3] != 0x04) return std::nullopt;
  const uint32_t xlen = get16(d + 10);
  if (available < 12 + size_t{xlen} || xlen < 12 || d[12] != 'S' || d[13] != 'k') return std::nullopt;
  const uint32_t len = get16(d + 14);
  if (len + 4 != xlen || len < 8 || get32(d + 16) != kVersion) return std::nullopt;
  const uint32_t n = get32(d + 20);
  if (n == 0 || n > kMaxPieces || len != 8 + 8 * n) return std::nullopt;
  Header h;
  h.bytes = 12 + size_t{xlen};
  for (uint32_t i = 0; i < n; ++i) h.pieces.push_back({get32(d + 24 + 8 * i), get32(d + 28 + 8 * i)});
  return h;
}

namespace {

// One piece: raw deflate from a fresh state, ended by a sync flush, inflated into `out` (its
// size: the index's), with its CRC-32. False when it does not inflate to exactly that.
// libdeflate inflates whole streams only: kFinalEmptyBlock after the piece makes it one, and
// the whole piece must be used up, to that last block's end, with no byte left over.
bool inflate_piece(std::vector<unsigned char>& in, std::vector<unsigned char>& out, uLong& crc) {
  thread_local std::unique_ptr<libdeflate_decompressor, void (*)(libdeflate_decompressor*)> inflater(
      libdeflate_alloc_decompressor(), libdeflate_free_decompressor);
  if (!inflater) return false;
  const size_t piece_bytes = in.size();
  in.insert(in.end(), std::begin(kFinalEmptyBlock), std::end(kFinalEmptyBlock));
  size_t used = 0, produced = 0;
  const libdeflate_result r =
      libdeflate_deflate_decompress_ex(inflater.get(), in.data(), in.size(), out.data(), out.size(), &used, &produced);
  in.resize(piece_bytes);
  crc = libdeflate_crc32(0, out.data(), out.size());
  return r == LIBDEFLATE_SUCCESS && used == piece_bytes + sizeof kFinalEmptyBlock && produced == out.size();
}

}  // namespace

std::optional<uint64_t> inflate_indexed_member(uint64_t at, uint64_t file_size, const ReadAt& read, uint64_t max_bytes,
                                               int threads, const std::function<void(const unsigned char*, size_t)>& put,
                                               const std::function<void(const std::string&)>& fail) {
  std::vector<unsigned char> head(12 + 65535);
  head.resize(read(at, head.data(), head.size()));
  const std::optional<Header> h = parse_indexed_header(head.data(), head.size());
  if (!h) return std::nullopt;
  // The pieces must lie within the file, before a final block and the 8-byte trailer, and
  // decompress to no more than the caller expects (a piece to at most deflate's 1032:1).
  uint64_t compressed = 0, decompressed = 0;
  for (const Piece& p : h->pieces) {
    if (uint64_t{p.decompressed_bytes} > 1032 * uint64_t{p.compressed_bytes} + 64) return std::nullopt;
    compressed += p.compressed_bytes;
    decompressed += p.decompressed_bytes;
  }
  const uint64_t first = at + h->bytes;
  if (first + compressed + 2 + 8 > file_size || decompressed > max_bytes) return std::nullopt;

  // Up to `threads` pieces are inflated at once, each by a worker that takes the next piece
  // as soon as it is done with one, into one of a ring of slots; they are handed to `put` in
  // order, as each is ready, so the caller's work overlaps the inflating (a batch inflated
  // together and then handed over left the caller idle while the batch's slowest piece ran).
  const size_t pieces = h->pieces.size();
  std::vector<uint64_t> offsets(pieces);
  uint32_t most_compressed = 0, most_decompressed = 0;
  for (size_t p = 0, o = first; p < pieces; o += h->pieces[p].compressed_bytes, ++p) {
    offsets[p] = o;
    most_compressed = std::max(most_compressed, h->pieces[p].compressed_bytes);
    most_decompressed = std::max(most_decompressed, h->pieces[p].decompressed_bytes);
  }
  const size_t workers = std::min(static_cast<size_t>(std::clamp(threads, 1, 4)), pieces);
  struct Slot {
    std::vector<unsigned char> in, out;  // sized once for the largest piece
    uLong crc = 0;
    enum class State { kFree, kBusy, kInflated, kCorrupt, kCut, kFailed } state = State::kFree;
    std::exception_ptr error;  // kFailed: what the read (or the room for it) threw, rethrown in order
  };
  std::vector<Slot> slots(workers + 1);  // (one more than the workers: one is being handed over)
  std::mutex m;
  std::condition_variable changed;
  size_t next_piece = 0;  // the next piece a worker takes
  bool stop = false;
  const auto work = [&] {
    std::unique_lock lock(m);
    while (true) {
      // Piece p goes to slot p % slots.size(), once the piece before it there was handed over.
      changed.wait(lock, [&] {
        return stop || next_piece == pieces || slots[next_piece % slots.size()].state == Slot::State::kFree;
      });
      if (stop || next_piece == pieces) return;
      const size_t p = next_piece++;
      Slot& slot = slots[p % slots.size()];
      slot.state = Slot::State::kBusy;
      lock.unlock();
      const Piece& piece = h->pieces[p];
      Slot::State done = Slot::State::kCut;
      try {
        // (Made once a slot and reused: on huge pages, faulted in 2 MB at a time, see huge_pages.hpp.)
        if (slot.out.capacity() < most_decompressed) {
          reserve_on_huge_pages(slot.in, size_t{most_compressed} + sizeof kFinalEmptyBlock);  // (inflate_piece appends it)
          reserve_on_huge_pages(slot.out, most_decompressed);
        }
        slot.in.resize(piece.compressed_bytes);
        slot.out.resize(piece.decompressed_bytes);
        if (read(offsets[p], slot.in.data(), slot.in.size()) == slot.in.size())
          done = inflate_piece(slot.in, slot.out, slot.crc) ? Slot::State::kInflated : Slot::State::kCorrupt;
      } catch (...) {  // (a read error: the caller's message, on the caller's thread)
        slot.error = std::current_exception();
        done = Slot::State::kFailed;
      }
      lock.lock();
      slot.state = done;
      changed.notify_all();
    }
  };
  std::vector<std::thread> pool;
  // Stops and joins the workers however this returns (a bad piece, or `put` throws).
  struct Joiner {
    std::vector<std::thread>& pool;
    std::mutex& m;
    std::condition_variable& changed;
    bool& stop;
    ~Joiner() {
      {
        std::lock_guard lock(m);
        stop = true;
      }
      changed.notify_all();
      for (std::thread& t : pool) t.join();
    }
  } joiner{pool, m, changed, stop};
  for (size_t w = 0; w < workers; ++w) pool.emplace_back(work);
  uLong crc = crc32(0L, Z_NULL, 0);
  for (size_t p = 0; p < pieces; ++p) {
    Slot& slot = slots[p % slots.size()];
    {
      std::unique_lock lock(m);
      changed.wait(lock, [&] { return slot.state != Slot::State::kFree && slot.state != Slot::State::kBusy; });
    }
    if (slot.state == Slot::State::kFailed) std::rethrow_exception(slot.error);
    if (slot.state == Slot::State::kCut) fail("is cut off inside a piece");
    if (slot.state == Slot::State::kCorrupt)
      fail("is corrupt in piece " + std::to_string(p + 1) + " of " + std::to_string(pieces));
    crc = crc32_combine(crc, slot.crc, static_cast<z_off_t>(slot.out.size()));
    put(slot.out.data(), slot.out.size());
    {
      std::lock_guard lock(m);
      slot.state = Slot::State::kFree;
    }
    changed.notify_all();
  }
  const uint64_t offset = first + compressed;
  // The final (empty) block, then CRC-32 and ISIZE.
  std::vector<unsigned char> tail(static_cast<size_t>(std::min<uint64_t>(file_size - offset, 1 << 16)));
  tail.resize(read(offset, tail.data(), tail.size()));
  z_stream z{};
  if (inflateInit2(&z, -15) != Z_OK) fail("cannot be inflated (zlib failed to start)");
  unsigned char none[1];
  z.next_in = tail.data();
  z.avail_in = static_cast<uInt>(tail.size());
  z.next_out = none;
  z.avail_out = sizeof none;
  const int r = inflate(&z, Z_FINISH);
  const uint64_t used = tail.size() - z.avail_in, extra = sizeof none - z.avail_out;
  inflateEnd(&z);
  if (r != Z_STREAM_END || extra != 0 || used + 8 > tail.size()) fail("does not end as its index says");
  const unsigned char* t = tail.data() + used;
  const uint32_t stored_crc = uint32_t{t[0]} | uint32_t{t[1]} << 8 | uint32_t{t[2]} << 16 | uint32_t{t[3]} << 24;
  const uint32_t stored_size = uint32_t{t[4]} | uint32_t{t[5]} << 8 | uint32_t{t[6]} << 16 | uint32_t{t[7]} << 24;
  if (stored_crc != static_cast<uint32_t>(crc) || stored_size != static_cast<uint32_t>(decompressed))
    fail("does not match its CRC-32 or length");
  return offset + used + 8;
}

}  // namespace skelnav::gzip_index
