#include <gtest/gtest.h>

#include "link/crc16.h"
#include "vectors.hpp"

TEST(Crc16, CheckValueOfTheCatalogue) {
  const uint8_t digits[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc16(digits, sizeof digits), 0x29B1);
}

TEST(Crc16, SharedVectors) {
  const auto rows = link_vectors::read("crc16.txt");
  ASSERT_GE(rows.size(), 5u);
  for (const auto &row : rows) {
    const auto data = link_vectors::unhex(row[0]);
    EXPECT_EQ(crc16(data.data(), uint16_t(data.size())), std::stoul(row[1], nullptr, 16)) << row[0];
  }
}

TEST(Crc16, UpdateInPiecesEqualsWhole) {
  const uint8_t data[] = {1, 2, 3, 4, 5, 6, 7};
  uint16_t c = crc16_update(CRC16_INIT, data, 3);
  c = crc16_update(c, data + 3, 4);
  EXPECT_EQ(c, crc16(data, sizeof data));
}
