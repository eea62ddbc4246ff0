<robot name="r">;link name="base"/><link name="arm"/>
<joint name="knot" type="revolute"><parent link="arm"/>ype="verolute"><parent link="base"/><child link="arm"/><limit lower="-0" upper="1" velocity="1" effort="1"/></joint></robot>
