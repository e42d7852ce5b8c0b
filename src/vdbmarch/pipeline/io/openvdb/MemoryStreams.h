#pragma once
/// @file MemoryStreams.h
/// Internal to the loader: the isolated reader's reply written into and read from memory
/// without copies (an OpenVDB stream of every grid it read).
#include <cstddef>
#include <ios>
#include <streambuf>
#include <string>

namespace vdbmarch {

/// Streams into a std::string without the copy std::ostringstream::str() makes.
class StringSink final : public std::streambuf {
public:
    explicit StringSink(std::string& s) : mS(s) {}

protected:
    int_type overflow(int_type c) override {
        if (!traits_type::eq_int_type(c, traits_type::eof())) mS.push_back(traits_type::to_char_type(c));
        return traits_type::not_eof(c);
    }
    std::streamsize xsputn(const char* p, std::streamsize n) override {
        mS.append(p, std::size_t(n));
        return n;
    }

private:
    std::string& mS;
};

/// Reads from memory without copying it.
class MemorySource final : public std::streambuf {
public:
    MemorySource(const char* p, std::size_t n) {
        char* b = const_cast<char*>(p);
        setg(b, b, b + n);
    }

protected:
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override {
        const off_type base = dir == std::ios_base::beg ? 0 : dir == std::ios_base::cur ? gptr() - eback() : egptr() - eback();
        const off_type to = base + off;
        if (to < 0 || to > egptr() - eback()) return pos_type(off_type(-1));
        setg(eback(), eback() + to, egptr());
        return pos_type(to);
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override {
        return seekoff(off_type(pos), std::ios_base::beg, which);
    }
};

}  // namespace vdbmarch
