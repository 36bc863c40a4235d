<?xml version="1.0"?>
<map><locations><location><pose><x>1</x><y>oops</y></pose></location></locations></map>
