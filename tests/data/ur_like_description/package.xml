<?xml version="1.0"?>
<package format="2">
  <name>ur_like_description</name>
  <version>0.1.0</version>
  <description>
    A UR-layout 6-DOF arm made for roledrake's tests (not a model of any
    vendor's robot): the second-arm example of docs/reference/arm.md.
  </description>
  <maintainer email="roledrake@example.invalid">roledrake developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
