<?xml version="1.0"?>
<package format="3">
  <name>rk6_description</name>
  <version>0.0.1</version>
  <description>armplan test fixture (robot7, session 7)</description>
  <maintainer email="none@example.com">armplan</maintainer>
  <license>Apache-2.0</license>
</package>
